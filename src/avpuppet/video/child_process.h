// A child process started without a shell, with its standard streams on pipes we own: the one
// runner for FFmpeg's programs (ffprobe.h's RunProgram, ffmpeg_encoder.h, audio_io.h).
//
// File descriptors are owned by UniqueFd (closed on destruction) and created close-on-exec, so
// a child started on one thread never inherits another child's pipe. Output is drained with
// poll(), which, unlike select(), has no limit on descriptor numbers.
//
// Thread safety: one ChildProcess is used from one thread at a time, except that its stderr
// descriptor may be read on another thread while the first writes to stdin.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace avp::video {

// An owned file descriptor; -1 for none.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.Release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { Reset(); }

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int Release();
  void Reset();  // closes it now

 private:
  int fd_ = -1;
};

// Where a child's standard stream goes.
enum class ChildStream {
  kInherit,  // ours
  kNull,     // /dev/null
  kPipe,     // a pipe we hold the other end of
};

struct ChildStreams {
  ChildStream in = ChildStream::kNull;
  ChildStream out = ChildStream::kPipe;
  ChildStream err = ChildStream::kPipe;
  // In a process group of its own: the terminal's Ctrl-C (SIGINT to the foreground group)
  // reaches only this process, which then decides what becomes of the child (live's recording
  // is completed on Ctrl-C). A signal that ends this process still stops it (RegisterChild).
  bool own_process_group = false;
};

class ChildProcess {
 public:
  // Starts args[0], looked up on PATH, with `args`. Throws std::runtime_error "cannot run
  // NAME: REASON (scripts/setup installs it)" if it cannot be started.
  ChildProcess(const std::vector<std::string>& args, ChildStreams streams);
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  // Kills (SIGKILL) and reaps a child still running.
  ~ChildProcess();

  // Our ends of the pipes (invalid where the stream is not a pipe).
  UniqueFd& in() { return in_; }
  UniqueFd& out() { return out_; }
  UniqueFd& err() { return err_; }

  // Writes all of `size` bytes to the child's stdin. Returns false if the child no longer
  // reads (EPIPE), without a SIGPIPE reaching the process.
  bool WriteInput(const void* data, std::size_t size);
  // Reads stdout and stderr (those that are pipes) to their ends, both at once, so the child
  // never blocks on a full pipe.
  void ReadOutputs(std::string* out, std::string* err);
  // Closes stdin, waits for the child and returns its exit status, or 128 + the signal that
  // killed it. Once only; later calls return the same status.
  int Wait();
  // SIGKILL, then Wait().
  int Kill();

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  UniqueFd in_, out_, err_;
};

// The last non-empty line of a program's output, for messages.
std::string LastLine(std::string_view text);

}  // namespace avp::video
