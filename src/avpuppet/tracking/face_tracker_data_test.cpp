// The loss test on real frames: a GRID speaker whose face is painted out for a stretch of
// frames, without any jump in the image, then comes back.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::tracking {
namespace {

// Covers the face with background: the columns at the left edge of the frame, copied across.
Image PaintOutFace(const Image& image, const Box& face) {
  Image out = image;
  const int c = image.channels();
  const int x0 = std::max(0, static_cast<int>(face.left - 0.3 * face.width));
  const int x1 = std::min(image.width(), static_cast<int>(face.Right() + 0.3 * face.width));
  const int y0 = std::max(0, static_cast<int>(face.top - 0.5 * face.height));
  for (int y = y0; y < image.height(); ++y) {
    std::uint8_t* row = out.row(y);
    for (int x = x0; x < x1; ++x)
      for (int k = 0; k < c; ++k) row[x * c + k] = row[((x - x0) % 20) * c + k];
  }
  return out;
}

TEST(FaceTrackerOnGrid, NoticesAFaceThatVanishesAndFindsItWhenItReturns) {
  const auto data = FindDataDir();
  if (!data) GTEST_SKIP() << "shared data (grid/s1) not found";
  video::SourceOptions source;
  source.path = *data / "grid" / "s1" / "bbaf2n.mpg";
  auto video = video::VideoSource::Open(source);
  std::vector<Frame> frames;
  Frame f;
  while (video->Read(&f)) frames.push_back(f);
  ASSERT_EQ(frames.size(), 75u);

  const TrackingOptions options;
  auto tracker = CreateFaceTracker(options);
  const int kGoneFrom = 20, kBackAt = 35;
  Box face;
  int stale = 0, found_while_gone = 0;
  for (int i = 0; i < 60; ++i) {
    Frame frame = frames[static_cast<std::size_t>(i)];
    if (i >= kGoneFrom && i < kBackAt) frame.image = PaintOutFace(frame.image, face);
    const TrackRecord r = tracker->Track(frame);
    if (i < kGoneFrom) {
      ASSERT_TRUE(r.success) << "frame " << i;
      face = BoundingBox(r.landmarks);
    } else if (i < kBackAt) {
      // Until the next appearance check the old track may linger; never after it.
      if (r.success) {
        ++found_while_gone;
        if (found_while_gone == i - kGoneFrom + 1) ++stale;
      }
    } else {
      EXPECT_TRUE(r.success) << "frame " << i;
      if (i == kBackAt) {
        EXPECT_EQ(r.box_source, BoxSource::kDetected);
      }
    }
  }
  std::printf("face painted out for %d frames: %d still reported (%d before the loss test ran)\n",
              kBackAt - kGoneFrom, found_while_gone, stale);
  EXPECT_LT(stale, options.tracker.verify_interval);
  EXPECT_EQ(found_while_gone, stale);  // no detection on the painted frames
  EXPECT_GE(tracker->Stats().losses, 1);
}

}  // namespace
}  // namespace avp::tracking
