// SIGINT and SIGTERM in ariso-server: one thread waits for them. While the
// volumes load a signal ends the process at once (exit status 0: nothing is
// in flight); once the server serves, it shuts the server down, with 5 s of
// grace for the calls in flight.
//
//   ShutdownOnSignal signals;  // first thing after the flags
//   ... credentials, listen, load the volumes, serve ...
//   signals.ServeUntilSignal(*server);
//   return 0;
#pragma once

#include <memory>

namespace grpc {
class Server;
}

namespace ariso::server {

class ShutdownOnSignal {
 public:
  // Blocks SIGINT and SIGTERM in the calling thread and starts the thread
  // that waits for them. Construct it before any other thread starts, so
  // that all inherit the mask and none is killed by the signal instead.
  ShutdownOnSignal();
  ShutdownOnSignal(const ShutdownOnSignal&) = delete;
  ShutdownOnSignal& operator=(const ShutdownOnSignal&) = delete;

  // From now on a signal shuts `server` down; returns once it has (the
  // server's Wait returned and its Shutdown is over).
  void ServeUntilSignal(grpc::Server& server);

 private:
  struct State;
  // Shared with the waiting thread, which outlives this object when main
  // returns early (signals.cc).
  const std::shared_ptr<State> state_;
};

}  // namespace ariso::server
