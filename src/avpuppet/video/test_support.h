// Test-only helpers shared by the video stage's tests: temporary folders, synthetic images, an
// in-memory VideoSource, and the ffmpeg program's decoding to compare ours with.
#pragma once

#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/core/types.h"
#include "avpuppet/video/audio_io.h"
#include "avpuppet/video/ffprobe.h"
#include "avpuppet/video/video_source.h"

namespace avp::video::test_support {

using avp::testing::TempDir;

// A smooth BGR pattern that moves with `phase`, so codecs compress it well and frames differ.
inline Image Pattern(int width, int height, int phase) {
  Image image(width, height, 3);
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row = image.row(y);
    for (int x = 0; x < width; ++x) {
      row[3 * x + 0] = static_cast<std::uint8_t>((x + 4 * phase) & 0xff);
      row[3 * x + 1] = static_cast<std::uint8_t>((y + 2 * phase) & 0xff);
      row[3 * x + 2] = static_cast<std::uint8_t>(((x + y) / 2 + 8 * phase) & 0xff);
    }
  }
  return image;
}

inline std::vector<std::uint8_t> Pixels(const Image& image) {
  return {image.data(), image.data() + image.stride() * static_cast<std::size_t>(image.height())};
}

// Runs `ffmpeg -nostdin -v error -y ARGS...` (test inputs made on the spot, as real files);
// throws std::runtime_error with ffmpeg's last message if it fails.
inline void Ffmpeg(std::vector<std::string> args) {
  args.insert(args.begin(), {"ffmpeg", "-nostdin", "-v", "error", "-y"});
  const ProgramResult result = RunProgram(args);
  if (result.status != 0) throw std::runtime_error("ffmpeg failed: " + result.last_error_line);
}

// The start time ffprobe reads for a stream ("a:0", "v:0"), in seconds.
inline double ProbedStart(const std::filesystem::path& path, const char* stream) {
  const ProgramResult r =
      RunProgram({"ffprobe", "-v", "error", "-select_streams", stream, "-show_entries",
                  "stream=start_time", "-of", "csv=p=0", path.string()});
  return std::stod(r.out);
}

// DecodeAudio gives exactly the samples of the ffmpeg program's `-ac 1 -f f32le` (its mono
// downmix, the way DecodeAudio once ran it), of a real signal, and its start offset is
// ffprobe's audio start minus video start.
inline void ExpectDecodedLikeTheFfmpegProgram(const std::filesystem::path& path) {
  SCOPED_TRACE(path.filename().string());
  const std::optional<AudioTrack> track = DecodeAudio(path);
  ASSERT_TRUE(track.has_value());
  const ProgramResult r =
      RunProgram({"ffmpeg", "-nostdin", "-v", "error", "-i", path.string(), "-map", "0:a:0", "-ac",
                  "1", "-f", "f32le", "-acodec", "pcm_f32le", "pipe:1"});
  ASSERT_EQ(r.status, 0) << r.last_error_line;
  std::vector<float> expected(r.out.size() / sizeof(float));
  std::memcpy(expected.data(), r.out.data(), expected.size() * sizeof(float));
  ASSERT_GT(expected.size(), std::size_t(track->sample_rate / 2));
  ASSERT_EQ(track->samples.size(), expected.size());
  double worst = 0.0, power = 0.0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    worst = std::max(worst, double(std::fabs(track->samples[i] - expected[i])));
    power += double(expected[i]) * expected[i];
  }
  EXPECT_EQ(worst, 0.0);
  EXPECT_GT(power / double(expected.size()), 1e-5);  // a real signal, not silence
  const bool has_video =
      !RunProgram({"ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                   "stream=index", "-of", "csv=p=0", path.string()})
           .out.empty();
  if (has_video) {
    EXPECT_NEAR(track->start_s, ProbedStart(path, "a:0") - ProbedStart(path, "v:0"), 1e-6);
  }
}

// Frames with the given timestamps. Source frame j is a (j + 1) x 1 grey image, so which source
// frame an output shows can be read off its width after resampling. A negative `count` makes
// the source endless (timestamps j / fps). `fail_after` >= 0 throws on that read.
class FakeSource : public VideoSource {
 public:
  explicit FakeSource(std::vector<double> timestamps, double fps)
      : timestamps_(std::move(timestamps)) {
    info_.native_fps = fps;
    info_.output_fps = fps;
    info_.width = 1;
    info_.height = 1;
    info_.frame_count = static_cast<int>(timestamps_.size());
    info_.description = "fake";
  }
  static std::vector<double> Uniform(int count, double fps) {
    std::vector<double> ts;
    for (int j = 0; j < count; ++j) ts.push_back(j / fps);
    return ts;
  }

  void set_endless(bool endless) { endless_ = endless; }
  void set_fail_after(int reads) { fail_after_ = reads; }
  std::atomic<int>* reads() { return &reads_; }

  const StreamInfo& Info() const override { return info_; }
  bool Read(Frame* frame) override {
    const int j = reads_.load();
    if (fail_after_ >= 0 && j == fail_after_) throw std::runtime_error("fake decode failure");
    double ts = 0;
    if (endless_) {
      ts = j / info_.native_fps;
    } else {
      if (static_cast<std::size_t>(j) >= timestamps_.size()) return false;
      ts = timestamps_[static_cast<std::size_t>(j)];
    }
    frame->index = j;
    frame->timestamp_s = ts;
    frame->image = Image(j + 1, 1, 1);
    ++reads_;
    return true;
  }

 private:
  std::vector<double> timestamps_;
  StreamInfo info_;
  bool endless_ = false;
  int fail_after_ = -1;
  std::atomic<int> reads_{0};
};

}  // namespace avp::video::test_support
