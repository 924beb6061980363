#include "signals.h"

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <thread>

#include <grpcpp/server.h>

namespace ariso::server {

// Not on main's stack: main may return (a refused configuration, no volume
// loaded) while the thread still waits, and ThreadSanitizer saw the exit
// handlers reuse the stack its sigwait read (docs/reliability.md).
struct ShutdownOnSignal::State {
  sigset_t signals;
  std::atomic<grpc::Server*> serving{nullptr};
  std::promise<void> stopped;
};

ShutdownOnSignal::ShutdownOnSignal() : state_(std::make_shared<State>()) {
  sigemptyset(&state_->signals);
  sigaddset(&state_->signals, SIGINT);
  sigaddset(&state_->signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &state_->signals, nullptr);
  std::thread([state = state_] {
    int sig = 0;
    sigwait(&state->signals, &sig);
    std::fprintf(stderr, "ariso-server: signal %d, shutting down\n", sig);
    grpc::Server* server = state->serving.load();
    if (server == nullptr) std::_Exit(0);
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
    state->stopped.set_value();
  }).detach();
}

void ShutdownOnSignal::ServeUntilSignal(grpc::Server& server) {
  state_->serving = &server;
  server.Wait();  // until the signal thread shuts it down
  state_->stopped.get_future().wait();
}

}  // namespace ariso::server
