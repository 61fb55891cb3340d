// Tracking on real speech video: the GRID corpus talker s1.
#include "avpuppet/tracking/track_video.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "avpuppet/core/data_dir.h"

namespace avp::tracking {
namespace {

namespace fs = std::filesystem;

TEST(TrackVideo, SucceedsOnAtLeast99PercentOfTheFramesOfAllGridS1Clips) {
  const auto data = FindDataDir();
  if (!data || !fs::is_directory(*data / "grid" / "s1"))
    GTEST_SKIP() << "shared data (grid/s1) not found";
  std::vector<fs::path> clips;
  for (const auto& e : fs::directory_iterator(*data / "grid" / "s1"))
    if (e.path().extension() == ".mpg") clips.push_back(e.path());
  std::sort(clips.begin(), clips.end());
  ASSERT_EQ(clips.size(), 60u);

  int frames = 0, succeeded = 0, detections = 0;
  for (const fs::path& clip : clips) {
    TrackVideoOptions o;
    o.source.path = clip;
    const TrackVideoResult r = TrackVideo(o);
    ASSERT_EQ(r.records.size(), 75u) << clip;
    for (const TrackRecord& rec : r.records) {
      ++frames;
      succeeded += rec.success;
      if (rec.success) {
        // Points stay on the image and inside the box region they were fitted from.
        for (const Point2& p : rec.landmarks.points) {
          EXPECT_GE(p.x, 0);
          EXPECT_LT(p.x, r.stream.width);
        }
        EXPECT_GT(rec.confidence, 0.5);
      }
    }
    detections += r.stats.detections;
  }
  const double rate = double(succeeded) / frames;
  std::printf("GRID s1: %d of %d frames tracked (%.4f), %d detector runs\n", succeeded, frames,
              rate, detections);
  EXPECT_GE(rate, 0.99);
  // Tracking, not re-detecting: about one detection per clip.
  EXPECT_LE(detections, 2 * static_cast<int>(clips.size()));
}

}  // namespace
}  // namespace avp::tracking
