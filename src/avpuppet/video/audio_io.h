// Sound as samples: decode a file's first audio stream to mono float PCM at its own sample rate
// (in the process, with FFmpeg's libraries: the same samples as `ffmpeg -ac 1 -f f32le`, without
// the two program starts that cost about 0.3 s a file), write a float WAV, and put a sound track
// under an already encoded video without touching its frames (Debian's `ffmpeg` program, through
// ffprobe.h's shell-free runner).
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

namespace avp::video {

struct AudioTrack {
  int sample_rate = 0;         // Hz, the stream's own
  std::vector<float> samples;  // mono (channels averaged), full scale +-1
  // Where sample 0 sits on the file's video clock, seconds (the audio stream's start time
  // minus the video stream's; 0 for a file without video). Decoders honour edit lists, so for
  // MP4s written by ffmpeg this is 0.
  double start_s = 0.0;
  double duration_s() const { return sample_rate > 0 ? double(samples.size()) / sample_rate : 0.0; }
};

// The first audio stream of `path`, or nothing if the file has none. Throws std::runtime_error
// (one line, naming the file) if the file cannot be read or decoded.
std::optional<AudioTrack> DecodeAudio(const std::filesystem::path& path);

// A mono 32-bit float WAV, written atomically. Throws std::runtime_error naming the file.
void WriteWav(const std::filesystem::path& path, int sample_rate,
              const std::vector<float>& samples);

struct MuxOptions {
  int audio_bitrate = 256000;  // AAC bit rate, bits/s
  // AAC low-pass, Hz; 0: the Nyquist frequency. ffmpeg's default (about 16 kHz at 44.1 kHz)
  // would remove a quarter of a white noise's power and so change its SNR.
  int audio_cutoff_hz = 0;
};

// `output` (MP4) = the video stream of `video`, copied (same frames, same timestamps), plus
// `audio` encoded to AAC from its first sample. Written atomically. Throws std::runtime_error
// with ffmpeg's message.
void MuxAudio(const std::filesystem::path& video, const std::filesystem::path& audio,
              int audio_sample_rate, const std::filesystem::path& output,
              const MuxOptions& options = {});

}  // namespace avp::video
