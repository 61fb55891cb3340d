#include "avpuppet/video/ffmpeg_encoder.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

#include "avpuppet/core/atomic_file.h"

extern char** environ;

namespace avp::video {
namespace fs = std::filesystem;

struct FfmpegEncoder::Impl {
  fs::path path, partial;
  EncoderOptions options;
  pid_t pid = -1;
  int input = -1;   // ffmpeg's stdin
  int errors = -1;  // ffmpeg's stderr
  std::string stderr_text;
  std::thread reader;  // drains stderr so ffmpeg never blocks on it

  std::string LastError() const {
    std::string_view text = stderr_text;
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
    const std::size_t nl = text.find_last_of('\n');
    return std::string(nl == std::string_view::npos ? text : text.substr(nl + 1));
  }

  int Wait() {
    if (input >= 0) close(input), input = -1;
    if (reader.joinable()) reader.join();
    int status = 0;
    if (pid > 0) {
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      pid = -1;
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  void Abandon() {
    if (pid > 0) kill(pid, SIGKILL);
    Wait();
    std::error_code ignored;
    fs::remove(partial, ignored);
  }
};

FfmpegEncoder::FfmpegEncoder(fs::path path, const EncoderOptions& o) : impl_(new Impl) {
  if (o.width <= 0 || o.height <= 0 || o.width % 2 || o.height % 2 || !(o.fps > 0))
    throw std::invalid_argument("encoder: bad frame size or rate");
  impl_->path = std::move(path);
  impl_->partial = PartialPath(impl_->path);
  impl_->options = o;
  // Fail early, with our own message, when the folder cannot take the file.
  { AtomicFileWriter probe(impl_->path); }

  char size[32], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", o.width, o.height);
  std::snprintf(rate, sizeof rate, "%.6f", o.fps);
  std::vector<std::string> args = {"ffmpeg", "-nostdin", "-v",       "error", "-y",
                                   "-f",     "rawvideo", "-pix_fmt", "bgr24", "-s",
                                   size,     "-r",       rate,       "-i",    "pipe:0"};
  if (!o.audio.empty()) {
    if (o.audio_start_s > 0) args.insert(args.end(), {"-ss", std::to_string(o.audio_start_s)});
    args.insert(args.end(), {"-i", o.audio.string(), "-map", "0:v:0", "-map", "1:a:0"});
    if (o.audio_codec == "aac")
      args.insert(args.end(), {"-c:a", "copy"});
    else
      args.insert(args.end(), {"-c:a", "aac", "-b:a", "160k"});
    args.push_back("-shortest");
  }
  args.insert(args.end(),
              {"-c:v", "libx264", "-preset", o.preset, "-crf", std::to_string(o.crf), "-pix_fmt",
               "yuv420p", "-movflags", "+faststart", "-f", "mp4", impl_->partial.string()});

  int in_pipe[2], err_pipe[2];
  if (pipe2(in_pipe, O_CLOEXEC) != 0 || pipe2(err_pipe, O_CLOEXEC) != 0)
    throw std::runtime_error("cannot create a pipe: " + std::string(std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_pipe[0], 0);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int spawned = posix_spawnp(&impl_->pid, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(in_pipe[0]);
  close(err_pipe[1]);
  impl_->input = in_pipe[1];
  impl_->errors = err_pipe[0];
  if (spawned != 0) {
    impl_->pid = -1;
    close(impl_->input);
    close(impl_->errors);
    throw std::runtime_error(std::string("cannot run ffmpeg: ") + std::strerror(spawned) +
                             " (scripts/setup installs it)");
  }
  // A write to a pipe whose reader died must be an error here, not a SIGPIPE death.
  ::signal(SIGPIPE, SIG_IGN);
  impl_->reader = std::thread([impl = impl_.get()] {
    char buf[1024];
    ssize_t n;
    while ((n = read(impl->errors, buf, sizeof buf)) > 0)
      impl->stderr_text.append(buf, static_cast<std::size_t>(n));
    close(impl->errors);
  });
}

FfmpegEncoder::~FfmpegEncoder() {
  if (impl_->pid > 0) impl_->Abandon();
  if (impl_->reader.joinable()) impl_->reader.join();
}

void FfmpegEncoder::Write(const Image& image) {
  const EncoderOptions& o = impl_->options;
  if (image.width() != o.width || image.height() != o.height || image.channels() != 3)
    throw std::invalid_argument("encoder: frame of the wrong size");
  const std::uint8_t* data = image.data();
  std::size_t left = image.stride() * static_cast<std::size_t>(image.height());
  while (left > 0) {
    const ssize_t n = write(impl_->input, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int status = impl_->Wait();
      throw std::runtime_error(impl_->path.string() + ": ffmpeg stopped (status " +
                               std::to_string(status) + "): " + impl_->LastError());
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

void FfmpegEncoder::Commit() {
  const int status = impl_->Wait();
  if (status != 0) {
    std::error_code ignored;
    fs::remove(impl_->partial, ignored);
    throw std::runtime_error(impl_->path.string() + ": ffmpeg failed (status " +
                             std::to_string(status) + "): " + impl_->LastError());
  }
  CommitPartial(impl_->partial, impl_->path);
}

}  // namespace avp::video
