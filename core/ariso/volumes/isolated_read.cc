#include "ariso/volumes/isolated_read.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <exception>
#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

// The child's messages, each a kind byte, a 64-bit length and the payload:
// what it reads ('N', a path), progress ('P', a double), its error ('E', a
// 32-bit code and the message) or its volume ('V', the header below,
// then 'S' with the samples).
struct VolumeHeader {
  int32_t dim = 3;
  int32_t type = 0;
  std::array<int64_t, 4> dims{};
  std::array<double, 4> spacing{}, origin{};
  int32_t has_to_world = 0;
  std::array<double, 12> to_world{};
};

int note_fd = -1;  // the child's message pipe; -1 outside a child
constexpr int kChildMessages = 3;

bool WriteAll(int fd, const char* data, size_t n) {
  while (n > 0) {
    const ssize_t w = write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    data += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

bool Send(int fd, char kind, const void* payload, uint64_t n) {
  char head[9];
  head[0] = kind;
  std::memcpy(head + 1, &n, 8);
  return WriteAll(fd, head, 9) && WriteAll(fd, static_cast<const char*>(payload), static_cast<size_t>(n));
}

// In the child: progress to the parent; never cancelled (the parent kills).
class PipeMonitor : public Monitor {
 public:
  void Progress(std::string_view stage, double fraction) const override {
    if (stage == "read") Send(note_fd, 'P', &fraction, sizeof fraction);
  }
};

[[noreturn]] void RunChild(int fd, absl::FunctionRef<absl::StatusOr<Volume>(const ReadOptions&)> read,
                           const ReadOptions& options) {
  note_fd = fd;
  prctl(PR_SET_PDEATHSIG, SIGKILL);  // ends with its parent
  // An assertion or a crash ends the child, whatever handlers the parent
  // installed (a fuzzer's, a sanitizer's).
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) signal(sig, SIG_DFL);
  signal(SIGPIPE, SIG_IGN);  // a parent that went away: writes fail, the child ends
  // A fresh stderr: another of the parent's threads may have held the old
  // one's lock when it forked, and an assertion's message would wait on it.
  stderr = fdopen(STDERR_FILENO, "w");
  setvbuf(stderr, nullptr, _IONBF, 0);
  PipeMonitor monitor;
  ReadOptions child = options;
  child.monitor = &monitor;
  absl::StatusOr<Volume> volume = absl::UnknownError("");
  try {
    volume = read(child);
  } catch (const std::exception& e) {
    volume = absl::InvalidArgumentError(absl::StrCat("the reader threw: ", e.what()));
  } catch (...) {
    volume = absl::InvalidArgumentError("the reader threw");
  }
  if (!volume.ok()) {
    const int32_t code = static_cast<int32_t>(volume.status().code());
    std::string payload(reinterpret_cast<const char*>(&code), 4);
    payload.append(volume.status().message().data(), volume.status().message().size());
    _exit(Send(fd, 'E', payload.data(), payload.size()) ? 0 : 1);
  }
  const bool sent = std::visit(
      [&](const auto& grid) {
        constexpr int D = std::remove_cvref_t<decltype(grid)>::kDim;
        VolumeHeader h;
        h.dim = D;
        h.type = static_cast<int32_t>(grid.type());
        for (int a = 0; a < D; ++a) {
          h.dims[a] = grid.dims[a];
          h.spacing[a] = grid.spacing[a];
          h.origin[a] = grid.origin[a];
        }
        h.has_to_world = grid.index_to_world.has_value();
        if (grid.index_to_world) h.to_world = *grid.index_to_world;
        return Send(fd, 'V', &h, sizeof h) &&
               grid.Visit([&](const auto& v) { return Send(fd, 'S', v.data(), v.size() * sizeof(v[0])); });
      },
      *volume);
  _exit(sent ? 0 : 1);
}

std::string SignalName(int signal) {
  switch (signal) {
    case SIGABRT: return "SIGABRT (an assertion or abort)";
    case SIGSEGV: return "SIGSEGV (a crash)";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGKILL: return "SIGKILL (killed, out of memory?)";
    default: return absl::StrCat("signal ", signal);
  }
}

// The parent's side: the child's messages, its stderr, its end.
class Child {
 public:
  Child(pid_t pid, int messages, int errors) : pid_(pid), fds_{messages, errors} {}
  ~Child() {
    for (int fd : fds_) {
      if (fd >= 0) close(fd);
    }
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  // Reads the child's answer; polls `monitor` for cancellation.
  absl::StatusOr<Volume> Answer(const std::string& what, const ReadOptions& options) {
    std::optional<absl::Status> error;
    while (true) {
      ARISO_RETURN_IF_ERROR(WaitForMessages(options.monitor));
      char kind = 0;
      uint64_t n = 0;
      if (!ReadExactly(&kind, 1)) break;  // the end of the pipe: the child ended
      if (!ReadExactly(reinterpret_cast<char*>(&n), 8)) break;
      if (kind == 'N' || kind == 'E') {
        if (n > (1 << 20)) break;
        std::string payload(static_cast<size_t>(n), '\0');
        if (!ReadExactly(payload.data(), payload.size())) break;
        if (kind == 'N') {
          file_ = payload;
        } else if (payload.size() >= 4) {
          int32_t code = 0;
          std::memcpy(&code, payload.data(), 4);
          error = absl::Status(static_cast<absl::StatusCode>(code), payload.substr(4));
        }
      } else if (kind == 'P' && n == sizeof(double)) {
        double fraction = 0;
        if (!ReadExactly(reinterpret_cast<char*>(&fraction), sizeof fraction)) break;
        if (options.monitor != nullptr) options.monitor->Progress("read", fraction);
      } else if (kind == 'V' && n == sizeof(VolumeHeader)) {
        VolumeHeader h;
        if (!ReadExactly(reinterpret_cast<char*>(&h), sizeof h)) break;
        return Samples(h, what, options);
      } else {
        break;
      }
    }
    const int status = End();
    if (error) return *error;
    return Died(what, status);
  }

 private:
  // Until the message pipe has something (or its end), keeping what the
  // child writes to stderr meanwhile and checking for cancellation.
  absl::Status WaitForMessages(const Monitor* monitor) {
    while (true) {
      // poll skips a closed stderr (-1).
      std::array<pollfd, 2> p{
          {{.fd = fds_[0], .events = POLLIN, .revents = 0}, {.fd = fds_[1], .events = POLLIN, .revents = 0}}};
      if (poll(p.data(), p.size(), 100) > 0) {
        if (p[1].revents != 0) DrainErrors();
        if (p[0].revents != 0) return absl::OkStatus();
      } else if (IsCancelled(monitor)) {
        return absl::CancelledError("read cancelled");
      }
    }
  }

  bool ReadExactly(char* dst, size_t n) {
    while (n > 0) {
      const ssize_t r = read(fds_[0], dst, n);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      dst += r;
      n -= static_cast<size_t>(r);
    }
    return true;
  }

  // Keeps the last lines the child wrote to stderr (GDCM's assertion, the
  // codec's complaint).
  void DrainErrors() {
    char buffer[4096];
    const ssize_t r = read(fds_[1], buffer, sizeof buffer);
    if (r <= 0) {
      close(fds_[1]);
      fds_[1] = -1;
      return;
    }
    stderr_.append(buffer, static_cast<size_t>(r));
    if (stderr_.size() > 8192) stderr_.erase(0, stderr_.size() - 4096);
  }

  absl::StatusOr<Volume> Samples(const VolumeHeader& h, const std::string& what, const ReadOptions& options) {
    if (h.dim != 3 && h.dim != 4) return absl::InternalError(absl::StrCat(what, ": the reader sent a bad volume"));
    const auto type = static_cast<ScalarType>(h.type);
    const std::span<const int64_t> dims(h.dims.data(), static_cast<size_t>(h.dim));
    ARISO_ASSIGN_OR_RETURN(const int64_t bytes, io_internal::CheckedSampleBytes(dims, type, options.max_bytes));
    char kind = 0;
    uint64_t n = 0;
    if (!ReadExactly(&kind, 1) || !ReadExactly(reinterpret_cast<char*>(&n), 8) || kind != 'S' ||
        n != static_cast<uint64_t>(bytes)) {
      return Died(what, End());
    }
    io_internal::SampleBuffer buffer(type, bytes);
    while (buffer.filled_bytes() < bytes) {
      ARISO_RETURN_IF_ERROR(WaitForMessages(options.monitor));
      // The size is our child's, checked above: one allocation.
      char* dst = buffer.Reserve(std::min<int64_t>(bytes - buffer.filled_bytes(), int64_t{1} << 20), bytes);
      const ssize_t r = read(fds_[0], dst, static_cast<size_t>(std::min<int64_t>(buffer.available(), 1 << 20)));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return Died(what, End());
      buffer.Commit(r);
    }
    End();
    ARISO_ASSIGN_OR_RETURN(
        Volume volume,
        io_internal::MakeVolume(dims, buffer.Take(), std::span<const double>(h.spacing.data(), dims.size()),
                                std::span<const double>(h.origin.data(), dims.size())));
    if (h.has_to_world != 0) std::visit([&](auto& g) { g.index_to_world = h.to_world; }, volume);
    return volume;
  }

  // Waits for the child; its wait status.
  int End() {
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    while (fds_[1] >= 0) DrainErrors();
    return status;
  }

  absl::Status Died(const std::string& what, int status) const {
    std::string how = WIFSIGNALED(status)
                          ? absl::StrCat("died of ", SignalName(WTERMSIG(status)))
                          : absl::StrCat("ended (exit code ", WEXITSTATUS(status), ") without an answer");
    std::string last;
    for (absl::string_view line : absl::StrSplit(stderr_, '\n', absl::SkipWhitespace())) {
      last = std::string(absl::StripAsciiWhitespace(line));
    }
    if (last.size() > 300) last = last.substr(0, 300) + "...";
    return absl::InvalidArgumentError(absl::StrCat(
        what, ": the reader process ", how, file_.empty() ? "" : absl::StrCat(" while reading ", file_),
        last.empty() ? "" : absl::StrCat(": ", last), "; the file is damaged or in a form its library cannot read"));
  }

  pid_t pid_;
  std::array<int, 2> fds_;  // messages, stderr
  std::string file_, stderr_;
};

// The two pipes of a reader process: its messages and its stderr.
struct Pipes {
  int messages[2] = {-1, -1}, errors[2] = {-1, -1};
  absl::Status Open(const std::string& what) {
    if (pipe2(messages, O_CLOEXEC) != 0 || pipe2(errors, O_CLOEXEC) != 0) {
      Close();
      return io_internal::ErrnoStatus(what, "make a pipe for", errno);
    }
    fcntl(messages[1], F_SETPIPE_SZ, 1 << 20);  // fewer switches for the samples (best effort)
    return absl::OkStatus();
  }
  void Close() {
    for (int* fd : {&messages[0], &messages[1], &errors[0], &errors[1]}) {
      if (*fd >= 0) close(*fd);
      *fd = -1;
    }
  }
  // The parent's side once the child runs (or `pid` < 0: it did not start).
  absl::StatusOr<Volume> Answer(pid_t pid, int error, const std::string& what, const ReadOptions& options) {
    close(messages[1]);
    close(errors[1]);
    if (pid < 0) {
      close(messages[0]);
      close(errors[0]);
      return absl::InternalError(absl::StrCat(what, ": cannot start a reader process: ", std::strerror(error)));
    }
    Child child(pid, messages[0], errors[0]);
    return child.Answer(what, options);
  }
};

}  // namespace

absl::StatusOr<Volume> ReadIsolated(const std::string& what,
                                    absl::FunctionRef<absl::StatusOr<Volume>(const ReadOptions&)> read,
                                    const ReadOptions& options) {
  // Already in a child: read here (its death names the file all the same).
  if (note_fd >= 0) return read(options);
  Pipes pipes;
  ARISO_RETURN_IF_ERROR(pipes.Open(what));
  const pid_t pid = fork();
  if (pid == 0) {
    // stdout too: the caller's stdout may be its answer (--json). Every
    // other descriptor closes: another thread's read may have made its pipes
    // and not yet closed their write ends when this fork copied them, and
    // kept open here they would hide that read's child's end from it.
    dup2(pipes.errors[1], STDERR_FILENO);
    dup2(pipes.errors[1], STDOUT_FILENO);
    dup2(pipes.messages[1], kChildMessages);
    close_range(kChildMessages + 1, ~0U, 0);
    RunChild(kChildMessages, read, options);
  }
  return pipes.Answer(pid, errno, what, options);
}

absl::StatusOr<Volume> ReadInNewProcess(const std::string& what, const std::vector<std::string>& argv,
                                        const ReadOptions& options) {
  Pipes pipes;
  ARISO_RETURN_IF_ERROR(pipes.Open(what));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipes.errors[1], STDERR_FILENO);
  posix_spawn_file_actions_adddup2(&actions, pipes.errors[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, pipes.messages[1], kChildMessages);
  posix_spawn_file_actions_addclosefrom_np(&actions, kChildMessages + 1);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return pipes.Answer(error == 0 ? pid : -1, error, what, options);
}

void ServeIsolatedRead(absl::FunctionRef<absl::StatusOr<Volume>(const ReadOptions&)> read, const ReadOptions& options) {
  RunChild(kChildMessages, read, options);
}

namespace io_internal {
void NoteReading(const std::string& file) {
  if (note_fd >= 0) Send(note_fd, 'N', file.data(), file.size());
}
}  // namespace io_internal

}  // namespace ariso
