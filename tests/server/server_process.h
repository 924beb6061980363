// A real ariso-server process on a free loopback port, for end-to-end tests.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "connection.h"
#include "isosurface.grpc.pb.h"

namespace ariso::testing {

// A catalog of VTK's head CT (ct_head_headsq.nrrd) as volume "head",
// default isovalue 1000; returns its path.
std::string HeadCatalog();

class ServerProcess {
 public:
  // Starts ARISO_SERVER with `args` plus --listen 127.0.0.1:0 and waits (up
  // to 60 s) until it prints `ready` followed by its port: by default the
  // line saying it serves, "bound to 127.0.0.1:" for the port it listens on
  // while it still loads. ok() is false when it exited instead; log() then
  // says why.
  explicit ServerProcess(const std::string& args, const std::string& ready = "listening on 127.0.0.1:");
  ~ServerProcess();  // SIGTERM, then waits for the exit
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  bool ok() const { return port_ > 0; }
  pid_t pid() const { return pid_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string log() const;  // its stderr so far
  // A stub on a plaintext channel to it.
  std::unique_ptr<ariso::v1::IsosurfaceService::Stub> Stub() const;
  // One Extract call with ariso-client's code, on a plaintext channel.
  client::Received Extract(const ariso::v1::ExtractRequest& request, double timeout_seconds = 300) const;

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_path_;
};

}  // namespace ariso::testing
