#include "avpuppet/video/ffprobe.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <system_error>

extern char** environ;

namespace avp::video {
namespace fs = std::filesystem;

namespace {

std::string LastLine(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
  const std::size_t nl = text.find_last_of('\n');
  return std::string(nl == std::string_view::npos ? text : text.substr(nl + 1));
}

// Reads both pipes to the end without deadlocking on either.
void Drain(int out_fd, int err_fd, std::string& out, std::string& err) {
  char buf[4096];
  bool out_open = true, err_open = true;
  while (out_open || err_open) {
    fd_set set;
    FD_ZERO(&set);
    if (out_open) FD_SET(out_fd, &set);
    if (err_open) FD_SET(err_fd, &set);
    const int ready = select(std::max(out_fd, err_fd) + 1, &set, nullptr, nullptr, nullptr);
    if (ready < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (auto [fd, open, text] : {std::tuple{out_fd, &out_open, &out}, {err_fd, &err_open, &err}}) {
      if (!*open || !FD_ISSET(fd, &set)) continue;
      const ssize_t n = read(fd, buf, sizeof buf);
      if (n <= 0)
        *open = false;
      else
        text->append(buf, static_cast<std::size_t>(n));
    }
  }
}

}  // namespace

ProgramResult RunProgram(const std::vector<std::string>& args) {
  int out_pipe[2], err_pipe[2];
  if (pipe(out_pipe) != 0 || pipe(err_pipe) != 0)
    throw std::runtime_error("cannot create a pipe: " + std::string(std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  posix_spawn_file_actions_addclose(&actions, out_pipe[0]);
  posix_spawn_file_actions_addclose(&actions, err_pipe[0]);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  ProgramResult result;
  if (spawned != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    throw std::runtime_error("cannot run " + args[0] + ": " + std::strerror(spawned) +
                             " (scripts/setup installs it)");
  }
  std::string err;
  Drain(out_pipe[0], err_pipe[0], result.out, err);
  close(out_pipe[0]);
  close(err_pipe[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.last_error_line = LastLine(err);
  return result;
}

std::optional<AudioStream> ProbeAudio(const fs::path& path) {
  const ProgramResult r =
      RunProgram({"ffprobe", "-v", "error", "-select_streams", "a:0", "-show_entries",
                  "stream=codec_name,duration", "-of", "csv=p=0", path.string()});
  if (r.status != 0)
    throw std::runtime_error(path.string() + ": cannot read audio (" + r.last_error_line + ")");
  const std::string line = LastLine(r.out);
  if (line.empty()) return std::nullopt;
  AudioStream stream;
  const std::size_t comma = line.find(',');
  stream.codec = line.substr(0, comma);
  if (comma != std::string::npos) {
    try {
      stream.duration_s = std::stod(line.substr(comma + 1));
    } catch (const std::exception&) {
      stream.duration_s = 0.0;  // "N/A"
    }
  }
  return stream;
}

double ProbeVideoDuration(const fs::path& path) {
  const ProgramResult r = RunProgram({"ffprobe", "-v", "error", "-show_entries", "format=duration",
                                      "-of", "csv=p=0", path.string()});
  if (r.status != 0)
    throw std::runtime_error(path.string() + ": cannot read (" + r.last_error_line + ")");
  try {
    return std::stod(LastLine(r.out));
  } catch (const std::exception&) {
    throw std::runtime_error(path.string() + ": no duration");
  }
}

}  // namespace avp::video
