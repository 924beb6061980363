#include "server_process.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>

#include <gtest/gtest.h>
#include <thread>

#include "test_util.h"

namespace ariso::testing {

std::string HeadCatalog() {
  const std::string path = TempDir() + "/head.toml";
  WriteFile(path, "[[volume]]\nid = \"head\"\npath = \"" + SharedData("ct_head_headsq.nrrd") + "\"\nisovalue = 1000\n");
  return path;
}

ServerProcess::ServerProcess(const std::string& args, const std::string& ready) {
  log_path_ = TempDir() + "/server.log";
  const std::string command =
      std::string("exec ") + ARISO_SERVER + " --listen 127.0.0.1:0 " + args + " 2>" + log_path_ + " >/dev/null";
  pid_ = fork();
  if (pid_ == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until) {
    const std::string text = log();
    if (const size_t at = text.find(ready); at != std::string::npos && text.find('\n', at) != std::string::npos) {
      port_ = std::atoi(text.c_str() + at + ready.size());
      return;
    }
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

ServerProcess::~ServerProcess() {
  if (pid_ <= 0) return;
  kill(pid_, SIGTERM);
  int status = 0;
  waitpid(pid_, &status, 0);
  // A clean shutdown exits 0; the sanitizer build also reports errors and
  // leaks of the server here.
  const std::string text = log();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "ariso-server ended with " << status << "\n" << text;
  for (const char* bad : {"AddressSanitizer", "LeakSanitizer", "ThreadSanitizer", "runtime error:"}) {
    EXPECT_EQ(text.find(bad), std::string::npos) << text;
  }
}

std::string ServerProcess::log() const { return ReadFile(log_path_); }

std::unique_ptr<ariso::v1::IsosurfaceService::Stub> ServerProcess::Stub() const {
  return ariso::v1::IsosurfaceService::NewStub(grpc::CreateChannel(address(), grpc::InsecureChannelCredentials()));
}

client::Received ServerProcess::Extract(const ariso::v1::ExtractRequest& request, double timeout_seconds) const {
  client::Connection connection;
  connection.server = address();
  connection.timeout = timeout_seconds;
  auto c = client::Client::Connect(connection);
  if (!c.ok()) {
    client::Received failed;
    failed.status = grpc::Status(grpc::StatusCode::INTERNAL, std::string(c.status().message()));
    return failed;
  }
  return c->Extract(request);
}

}  // namespace ariso::testing
