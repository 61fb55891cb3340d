// The source's sound in the avatar video: probe a file for an audio stream and mux it, copied
// when the MP4 can carry it (AAC) and re-encoded to AAC otherwise, with FFmpeg's own programs
// (ffprobe, ffmpeg from Debian's `ffmpeg`). The result goes through a temporary name.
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

// Writes `output`: the video stream of `video_only` and the first audio stream of
// `audio_source`, starting `audio_start_s` into it, cut to the video's length. Throws
// std::runtime_error with ffmpeg's last message line on failure, leaving no output.
void MuxAudio(const std::filesystem::path& video_only, const std::filesystem::path& audio_source,
              const std::filesystem::path& output, double audio_start_s = 0.0);

// Runs a program (found on PATH) with `args`, without a shell. Returns its exit status and
// what it wrote to stdout (stderr: its last line, for messages).
struct ProgramResult {
  int status = -1;
  std::string out;
  std::string last_error_line;
};
ProgramResult RunProgram(const std::vector<std::string>& args);

}  // namespace avp::video
