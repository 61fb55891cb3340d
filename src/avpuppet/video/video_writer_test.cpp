#include "avpuppet/video/video_writer.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include <gtest/gtest.h>

#include "avpuppet/video/test_support.h"
#include "avpuppet/video/video_source.h"

namespace avp::video {
namespace {

namespace fs = std::filesystem;
using test_support::Pattern;
using test_support::TempDir;

int FileCount(const fs::path& dir) {
  return static_cast<int>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

double MeanAbsDifference(const Image& a, const Image& b) {
  double sum = 0;
  const std::size_t n = a.stride() * static_cast<std::size_t>(a.height());
  for (std::size_t i = 0; i < n; ++i) sum += std::abs(int(a.data()[i]) - int(b.data()[i]));
  return sum / static_cast<double>(n);
}

TEST(VideoWriterTest, WrittenVideoReadsBack) {
  TempDir dir;
  const fs::path path = dir.path() / "out.mp4";
  constexpr int kWidth = 160, kHeight = 120, kFrames = 30;
  {
    VideoWriter writer(path, kWidth, kHeight, 25);
    for (int i = 0; i < kFrames; ++i) writer.Write(Pattern(kWidth, kHeight, i));
    // While writing, only the temporary file exists, and it keeps the .mp4 extension.
    ASSERT_EQ(FileCount(dir.path()), 1);
    const fs::path partial = fs::directory_iterator(dir.path())->path();
    EXPECT_EQ(partial.extension(), ".mp4");
    EXPECT_NE(partial.filename().string().find("out.partial-"), std::string::npos);
    writer.Commit();
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_EQ(FileCount(dir.path()), 1);

  SourceOptions options;
  options.path = path;
  auto source = VideoSource::Open(options);
  EXPECT_EQ(source->Info().width, kWidth);
  EXPECT_EQ(source->Info().height, kHeight);
  EXPECT_NEAR(source->Info().native_fps, 25, 1e-6);
  Frame frame;
  int n = 0;
  while (source->Read(&frame)) {
    EXPECT_NEAR(frame.timestamp_s, n / 25.0, 1e-3);
    // Lossy, but recognisably the frame that was written.
    EXPECT_LT(MeanAbsDifference(frame.image, Pattern(kWidth, kHeight, n)), 8.0) << n;
    ++n;
  }
  EXPECT_EQ(n, kFrames);
}

TEST(VideoWriterTest, WithoutCommitNothingRemains) {
  TempDir dir;
  {
    VideoWriter writer(dir.path() / "out.mp4", 64, 48, 25);
    for (int i = 0; i < 5; ++i) writer.Write(Pattern(64, 48, i));
  }
  EXPECT_EQ(FileCount(dir.path()), 0);
}

TEST(VideoWriterTest, RejectsMismatchedFrames) {
  TempDir dir;
  VideoWriter writer(dir.path() / "out.mp4", 64, 48, 25);
  EXPECT_THROW(writer.Write(Pattern(48, 64, 0)), std::runtime_error);
  EXPECT_THROW(writer.Write(Image(64, 48, 1)), std::runtime_error);
  writer.Write(Pattern(64, 48, 0));
  writer.Commit();
  EXPECT_THROW(writer.Write(Pattern(64, 48, 0)), std::runtime_error);
}

TEST(VideoWriterTest, BadArgumentsThrow) {
  TempDir dir;
  EXPECT_THROW(VideoWriter(dir.path() / "out.mp4", 0, 48, 25), std::runtime_error);
  EXPECT_THROW(VideoWriter(dir.path() / "out.mp4", 64, 48, 0), std::runtime_error);
  EXPECT_THROW(VideoWriter(dir.path() / "missing_dir" / "out.mp4", 64, 48, 25), std::runtime_error);
  EXPECT_EQ(FileCount(dir.path()), 0);
}

TrackRecord SyntheticRecord() {
  TrackRecord record;
  record.frame = 12;
  record.success = true;
  record.confidence = 0.87;
  record.face_box = {40, 30, 80, 80};
  record.box_source = BoxSource::kDetected;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const double angle = 2 * 3.14159265358979 * i / kLandmarkCount;
    record.landmarks[i] = {80 + 30 * std::cos(angle), 70 + 30 * std::sin(angle)};
  }
  return record;
}

int ChangedPixels(const Image& a, const Image& b, int x0, int y0, int x1, int y1) {
  int changed = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      for (int c = 0; c < 3; ++c) {
        if (a.row(y)[3 * x + c] != b.row(y)[3 * x + c]) {
          ++changed;
          break;
        }
      }
    }
  }
  return changed;
}

TEST(DrawTrackOverlayTest, DrawsOnACopy) {
  const Image image(160, 140, 3);
  const Image drawn = DrawTrackOverlay(image, SyntheticRecord());
  ASSERT_EQ(drawn.width(), 160);
  ASSERT_EQ(drawn.height(), 140);
  ASSERT_EQ(drawn.channels(), 3);
  EXPECT_EQ(test_support::Pixels(image),
            test_support::Pixels(Image(160, 140, 3)));  // input untouched
  // Around a landmark (point 0 at (110, 70)) and on the box's left edge, pixels changed;
  // far from both, in the bottom-right corner, nothing did.
  EXPECT_GT(ChangedPixels(image, drawn, 107, 67, 114, 74), 10);
  EXPECT_GT(ChangedPixels(image, drawn, 38, 50, 43, 90), 20);
  EXPECT_EQ(ChangedPixels(image, drawn, 140, 120, 160, 140), 0);
  // The label sits in the top-left corner.
  EXPECT_GT(ChangedPixels(image, drawn, 0, 0, 100, 20), 50);
}

TEST(DrawTrackOverlayTest, FailedFrameHasLabelButNoPoints) {
  const Image image(160, 140, 3);
  TrackRecord record = SyntheticRecord();
  record.success = false;
  record.box_source = BoxSource::kNone;
  const Image drawn = DrawTrackOverlay(image, record);
  EXPECT_EQ(ChangedPixels(image, drawn, 30, 30, 160, 140), 0);
  EXPECT_GT(ChangedPixels(image, drawn, 0, 0, 100, 20), 50);
}

TEST(DrawTrackOverlayTest, GreyInputGivesColourOutput) {
  const Image drawn = DrawTrackOverlay(Image(100, 100, 1), SyntheticRecord());
  EXPECT_EQ(drawn.channels(), 3);
}

}  // namespace
}  // namespace avp::video
