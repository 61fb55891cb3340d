// H.264 (+ AAC audio) MP4 through Debian's `ffmpeg` program: raw BGR frames go down a pipe,
// x264 encodes them with a preset chosen for speed, and the source's audio is muxed in the same
// pass (copied if AAC, else re-encoded to AAC). The file appears under its final name only on
// Commit().
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "avpuppet/core/types.h"

namespace avp::video {

struct EncoderOptions {
  int width = 0, height = 0;  // even
  double fps = 25.0;
  std::string preset = "superfast";  // x264 preset: speed first, the avatar compresses well
  int crf = 20;                      // x264 quality (lower: better, larger)
  std::filesystem::path audio;       // empty: no audio
  std::string audio_codec;           // the audio stream's codec ("aac": copied)
  double audio_start_s = 0.0;        // where in `audio` the video's first frame is
  // Silence before the sound: it starts this long after the video's first frame (re-encoded).
  double audio_delay_s = 0.0;
  // The audio may end before the video (a recording's sound cut short): padded with silence to
  // the video's end, so re-encoded (AAC) even when it is AAC. Without it the sound's end ends the
  // stream, and Write() then fails.
  bool pad_audio = false;
  // ffmpeg in a process group of its own, out of the terminal's Ctrl-C (ChildStreams), so that
  // the caller can still complete the file after one.
  bool own_process_group = false;
};

// The container an output's name asks for, by its extension (any case): "mp4" (.mp4, .m4v),
// "mov" (.mov) or "matroska" (.mkv), the ones that hold what avpuppet writes (H.264 and AAC);
// nullopt for any other name.
std::optional<std::string> ContainerFor(const std::filesystem::path& output);
// "" if ContainerFor(output) has one, else a one-line reason naming `output`.
std::string CheckVideoOutputName(const std::filesystem::path& output);

class FfmpegEncoder {
 public:
  // Starts ffmpeg writing to a temporary name beside `path`, in the container its name asks for.
  // Throws std::invalid_argument for a name CheckVideoOutputName refuses, std::runtime_error if
  // ffmpeg cannot start or the folder is not writable.
  FfmpegEncoder(std::filesystem::path path, const EncoderOptions& options);
  ~FfmpegEncoder();
  FfmpegEncoder(const FfmpegEncoder&) = delete;
  FfmpegEncoder& operator=(const FfmpegEncoder&) = delete;

  // A BGR image of the configured size. Throws std::runtime_error if ffmpeg has stopped.
  void Write(const Image& image);
  // Ends the stream, waits for ffmpeg and renames the file into place. Throws with ffmpeg's
  // last message on failure. Without a Commit that succeeded, the temporary file is removed,
  // whatever failed (the destructor removes it).
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avp::video
