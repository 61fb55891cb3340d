// What FFmpeg's own prober (ffprobe, from Debian's `ffmpeg`) says about a file's audio and
// duration, for muxing the source's sound into the avatar video (ffmpeg_encoder.h), and a small
// shell-free runner for FFmpeg's programs.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace avp::video {

struct AudioStream {
  std::string codec;        // e.g. "aac", "mp2"
  double duration_s = 0.0;  // 0 when the container does not say
};

// The first audio stream of `path`, or nothing if it has none. Throws std::runtime_error if
// ffprobe cannot run or cannot read the file.
std::optional<AudioStream> ProbeAudio(const std::filesystem::path& path);

// Duration of the first video stream (or the container) in seconds, as ffprobe reads it.
double ProbeVideoDuration(const std::filesystem::path& path);

// Runs a program (found on PATH) with `args`, without a shell. Returns its exit status and
// what it wrote to stdout (stderr: its last line, for messages).
struct ProgramResult {
  int status = -1;
  std::string out;
  std::string last_error_line;
};
ProgramResult RunProgram(const std::vector<std::string>& args);

}  // namespace avp::video
