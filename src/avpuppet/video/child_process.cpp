#include "avpuppet/video/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "avpuppet/core/temporaries.h"

extern char** environ;

namespace avp::video {

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) {
    Reset();
    fd_ = other.Release();
  }
  return *this;
}

int UniqueFd::Release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void UniqueFd::Reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

namespace {

// {read end, write end}, both close-on-exec (the child gets its end through dup2, which
// clears the flag on the copy).
std::pair<UniqueFd, UniqueFd> Pipe() {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error("cannot create a pipe: " + std::string(std::strerror(errno)));
  return {UniqueFd(fds[0]), UniqueFd(fds[1])};
}

// posix_spawn_file_actions_t, destroyed on scope exit.
class FileActions {
 public:
  FileActions() { posix_spawn_file_actions_init(&actions_); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
  posix_spawn_file_actions_t* get() { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_;
};

}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& args, ChildStreams streams) {
  if (args.empty()) throw std::invalid_argument("no program to run");
  FileActions actions;
  UniqueFd child_ends[3];  // closed here once the child has its copies
  const ChildStream kinds[3] = {streams.in, streams.out, streams.err};
  UniqueFd* ours[3] = {&in_, &out_, &err_};
  for (int fd = 0; fd < 3; ++fd) {
    if (kinds[fd] == ChildStream::kNull) {
      posix_spawn_file_actions_addopen(actions.get(), fd, "/dev/null",
                                       fd == 0 ? O_RDONLY : O_WRONLY, 0);
    } else if (kinds[fd] == ChildStream::kPipe) {
      auto [read_end, write_end] = Pipe();
      *ours[fd] = fd == 0 ? std::move(write_end) : std::move(read_end);
      child_ends[fd] = fd == 0 ? std::move(read_end) : std::move(write_end);
      posix_spawn_file_actions_adddup2(actions.get(), child_ends[fd].get(), fd);
    }
  }
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  if (streams.own_process_group) {
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attributes, 0);
  }
  const int spawned =
      posix_spawnp(&pid_, argv[0], actions.get(), &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0) {
    pid_ = -1;
    throw std::runtime_error("cannot run " + args[0] + ": " + std::strerror(spawned) +
                             " (scripts/setup installs it)");
  }
  RegisterChild(pid_);  // a signal that ends this process stops it first (temporaries.h)
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0) Kill();
}

bool ChildProcess::WriteInput(const void* data, std::size_t size) {
  // SIGPIPE is blocked on this thread only while writing; one raised by a write to a dead
  // reader is taken back off the thread's pending set, so it never reaches the process.
  sigset_t pipe_signal, old_mask;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_signal, &old_mask);
  const auto* bytes = static_cast<const unsigned char*>(data);
  bool ok = true;
  while (size > 0) {
    const ssize_t n = ::write(in_.get(), bytes, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = false;
      break;
    }
    bytes += n;
    size -= static_cast<std::size_t>(n);
  }
  if (!ok && errno == EPIPE) {
    sigset_t pending;
    sigpending(&pending);
    if (sigismember(&pending, SIGPIPE) && !sigismember(&old_mask, SIGPIPE)) {
      const timespec no_wait{0, 0};
      sigtimedwait(&pipe_signal, nullptr, &no_wait);
    }
  }
  pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
  return ok;
}

void ChildProcess::ReadOutputs(std::string* out, std::string* err) {
  pollfd fds[2] = {{out_.get(), POLLIN, 0}, {err_.get(), POLLIN, 0}};
  std::string* texts[2] = {out, err};
  char buf[4096];
  int open = int(out_.valid()) + int(err_.valid());
  while (open > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || fds[k].revents == 0) continue;
      const ssize_t n = ::read(fds[k].fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        fds[k].fd = -1;  // poll skips negative descriptors
        --open;
      } else if (texts[k] != nullptr) {
        texts[k]->append(buf, static_cast<std::size_t>(n));
      }
    }
  }
}

int ChildProcess::Wait() {
  in_.Reset();
  if (pid_ > 0) {
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    UnregisterChild(pid_);
    pid_ = -1;
    status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  return status_;
}

int ChildProcess::Kill() {
  if (pid_ > 0) ::kill(pid_, SIGKILL);
  return Wait();
}

std::string LastLine(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
  const std::size_t nl = text.find_last_of('\n');
  return std::string(nl == std::string_view::npos ? text : text.substr(nl + 1));
}

}  // namespace avp::video
