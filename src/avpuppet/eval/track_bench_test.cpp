#include "avpuppet/eval/track_bench.h"

#include <gtest/gtest.h>

#include "avpuppet/core/data_dir.h"

namespace avp::eval {
namespace {

TEST(BenchTrack, TrackingAgreesWithDetectEveryFrameOnGridClips) {
  const auto data = FindDataDir();
  if (!data) GTEST_SKIP() << "shared data (grid) not found";
  for (const char* id : {"bbaf2n", "pbbp2n", "lrbzzp"}) {
    const auto clip = *data / "grid" / "s1" / (std::string(id) + ".mpg");
    if (!std::filesystem::exists(clip)) continue;
    const ClipBench b = BenchTrack(clip, {});
    std::printf(
        "%s: decode %.0f fps, dlib %.0f fps, track %.0f fps, mean diff %.4f, jitter %.4f "
        "vs dlib %.4f\n",
        id, b.decode_fps, b.dlib_fps, b.track_fps, b.agreement.mean_normalised_difference,
        b.track_jitter, b.dlib_jitter);
    EXPECT_EQ(b.frames, 75);
    EXPECT_EQ(b.agreement.frames_compared, 75) << id;
    // Drift would show as a growing difference; dlib's own frame-to-frame jitter is ~0.01.
    EXPECT_LT(b.agreement.mean_normalised_difference, 0.02) << id;
    // Tracking from the previous frame, with sub-pixel points, shakes less than detecting anew.
    EXPECT_LT(b.track_jitter, b.dlib_jitter) << id;
  }
}

}  // namespace
}  // namespace avp::eval
