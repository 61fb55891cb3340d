// Decoding the shared real clips: GRID, the talking-head clips and the 300-W HELEN folder.
#include "avpuppet/video/video_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/video/test_support.h"

namespace avp::video {
namespace {

namespace fs = std::filesystem;

class VideoDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto data = FindDataDir();
    if (!data) {
      GTEST_SKIP() << "shared data folder not found (set AVP_DATA_DIR or provide "
                      "../shared/data beside the source tree)";
    }
    data_ = *data;
  }

  fs::path Require(const fs::path& relative) {
    const fs::path path = data_ / relative;
    if (!fs::exists(path)) ADD_FAILURE() << "missing data: " << path;
    return path;
  }

  static std::vector<fs::path> Clips(const fs::path& folder) {
    std::vector<fs::path> clips;
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (entry.path().extension() == ".mpg") clips.push_back(entry.path());
    }
    std::sort(clips.begin(), clips.end());
    return clips;
  }

  static std::unique_ptr<VideoSource> OpenPath(const fs::path& path, double resample_fps = 0) {
    SourceOptions options;
    options.path = path;
    options.resample_fps = resample_fps;
    return VideoSource::Open(options);
  }

  fs::path data_;
};

void ExpectGridClip(VideoSource& source, const fs::path& clip) {
  SCOPED_TRACE(clip.string());
  const StreamInfo& info = source.Info();
  EXPECT_EQ(info.width, 360);
  EXPECT_EQ(info.height, 288);
  EXPECT_DOUBLE_EQ(info.native_fps, 25);
  EXPECT_DOUBLE_EQ(info.output_fps, 25);
  EXPECT_EQ(info.frame_count, 75);
  Frame frame;
  int n = 0;
  while (source.Read(&frame)) {
    EXPECT_EQ(frame.index, n);
    EXPECT_NEAR(frame.timestamp_s, n * 0.04, 1e-6);
    if (n == 0) {
      EXPECT_EQ(frame.timestamp_s, 0.0);
    }
    ASSERT_EQ(frame.image.width(), 360);
    ASSERT_EQ(frame.image.height(), 288);
    ASSERT_EQ(frame.image.channels(), 3);
    ++n;
  }
  EXPECT_EQ(n, 75);
}

TEST_F(VideoDataTest, EveryGridClipHas75FramesAt25Fps) {
  const std::vector<fs::path> clips = Clips(Require("grid/s1"));
  EXPECT_EQ(clips.size(), 60u);
  const auto start = std::chrono::steady_clock::now();
  for (const fs::path& clip : clips) {
    auto source = OpenPath(clip);
    ExpectGridClip(*source, clip);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "decoded " << clips.size() * 75 << " GRID frames in " << seconds << " s ("
            << clips.size() * 75 / seconds << " fps, open included)\n";
  RecordProperty("grid_decode_fps", static_cast<int>(clips.size() * 75 / seconds));
}

TEST_F(VideoDataTest, MultiSpeakerGridClips) {
  const std::vector<fs::path> clips = Clips(Require("grid/multi_speaker"));
  EXPECT_EQ(clips.size(), 5u);
  for (const fs::path& clip : clips) {
    auto source = OpenPath(clip);
    ExpectGridClip(*source, clip);
  }
}

TEST_F(VideoDataTest, GridAt25FpsResamplingIsIdentity) {
  const fs::path clip = Require("grid/s1/bbaf2n.mpg");
  auto plain = OpenPath(clip);
  auto resampled = OpenPath(clip, 25);
  Frame a, b;
  int n = 0;
  while (plain->Read(&a)) {
    ASSERT_TRUE(resampled->Read(&b));
    EXPECT_EQ(b.index, n);
    EXPECT_NEAR(b.timestamp_s, n * 0.04, 1e-9);
    ASSERT_EQ(test_support::Pixels(a.image), test_support::Pixels(b.image)) << n;
    ++n;
  }
  EXPECT_FALSE(resampled->Read(&b));
  EXPECT_EQ(n, 75);
}

TEST_F(VideoDataTest, PrefetchingMatchesPlainDecode) {
  const fs::path clip = Require("grid/s1/bbaf2n.mpg");
  auto plain = OpenPath(clip);
  PrefetchingSource prefetching(OpenPath(clip), 4);
  EXPECT_EQ(prefetching.Info().width, 360);
  EXPECT_EQ(prefetching.Info().description, plain->Info().description);
  Frame a, b;
  int n = 0;
  while (plain->Read(&a)) {
    ASSERT_TRUE(prefetching.Read(&b)) << n;
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.timestamp_s, b.timestamp_s);
    ASSERT_EQ(test_support::Pixels(a.image), test_support::Pixels(b.image)) << n;
    ++n;
  }
  EXPECT_FALSE(prefetching.Read(&b));
  EXPECT_EQ(n, 75);
}

TEST_F(VideoDataTest, PrefetchingDestroyedEarlyDoesNotHang) {
  const auto start = std::chrono::steady_clock::now();
  {
    PrefetchingSource prefetching(OpenPath(Require("grid/s1/bbaf2n.mpg")), 8);
    Frame frame;
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(prefetching.Read(&frame));
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST_F(VideoDataTest, TalkingHeadClip) {
  auto source = OpenPath(Require("talking_heads/WDA_KatieHill_000.mp4"));
  EXPECT_EQ(source->Info().width, 512);
  EXPECT_EQ(source->Info().height, 512);
  EXPECT_DOUBLE_EQ(source->Info().native_fps, 25);
  EXPECT_EQ(source->Info().frame_count, 200);
  Frame frame;
  int n = 0;
  while (source->Read(&frame)) {
    EXPECT_NEAR(frame.timestamp_s, n * 0.04, 1e-6);
    ++n;
  }
  EXPECT_EQ(n, 200);
}

TEST_F(VideoDataTest, SoundIsDecodedInTheProcessAsTheFfmpegProgramDecodesIt) {
  for (const char* clip : {"grid/s1/bbaf2n.mpg", "grid/s1/sran9s.mpg",
                           "talking_heads/WDA_KatieHill_000.mp4", "talking_heads/face_2.mp4"})
    test_support::ExpectDecodedLikeTheFfmpegProgram(Require(clip));
}

TEST_F(VideoDataTest, ThirtyFpsClipResampledTo25) {
  const fs::path clip = Require("talking_heads/d18.mp4");
  auto native = OpenPath(clip);
  EXPECT_EQ(native->Info().width, 480);
  EXPECT_EQ(native->Info().height, 480);
  EXPECT_NEAR(native->Info().native_fps, 30, 1e-6);
  std::vector<std::vector<std::uint8_t>> source_frames;
  Frame frame;
  while (native->Read(&frame)) {
    EXPECT_NEAR(frame.timestamp_s, frame.index / 30.0, 1e-6);
    source_frames.push_back(test_support::Pixels(frame.image));
  }
  ASSERT_EQ(source_frames.size(), 216u);

  auto resampled = OpenPath(clip, 25);
  EXPECT_DOUBLE_EQ(resampled->Info().output_fps, 25);
  EXPECT_NEAR(resampled->Info().native_fps, 30, 1e-6);
  int k = 0;
  while (resampled->Read(&frame)) {
    EXPECT_EQ(frame.index, k);
    EXPECT_NEAR(frame.timestamp_s, k / 25.0, 1e-12);
    // Output k shows source frame round(1.2 k): the one nearest in time, never interpolated.
    const auto j = static_cast<std::size_t>(std::floor(k * 30.0 / 25.0 + 0.5));
    ASSERT_LT(j, source_frames.size());
    EXPECT_TRUE(test_support::Pixels(frame.image) == source_frames[j]) << "k=" << k;
    ++k;
  }
  EXPECT_EQ(k, 180);  // 216 * 25 / 30
  EXPECT_EQ(ExpectedFrames(native->Info()), 216);
  EXPECT_EQ(ExpectedFrames(resampled->Info()), 180);
}

TEST_F(VideoDataTest, HelenFolderWithDifferingSizesErrorsNamingTheFile) {
  const fs::path folder = Require("faces300w/test/helen");
  auto source = OpenPath(folder);  // kAuto: folder
  EXPECT_EQ(source->Info().frame_count, 165);
  Frame frame;
  int read = 0;
  try {
    while (source->Read(&frame)) ++read;
    FAIL() << "expected an image size error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("image size differs in folder: " + folder.string(), 0), 0u) << message;
    EXPECT_NE(message.find(".jpg"), std::string::npos) << message;
  }
  EXPECT_GE(read, 1);
}

}  // namespace
}  // namespace avp::video
