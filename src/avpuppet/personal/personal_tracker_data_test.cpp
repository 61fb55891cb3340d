// A personal tracker on GRID s1: trained on some clips (labelled by the generic tracker,
// denoised through the articulatory model), compared with the generic tracker on others.
#include "avpuppet/personal/personal_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/eval/tracker_comparison.h"

namespace avp::personal {
namespace {

namespace fs = std::filesystem;

TEST(PersonalTracker, AsmOnOneSpeakerAgreesWithTheGenericTrackerAndIsSteadier) {
  const auto data = FindDataDir();
  if (!data || !fs::is_directory(*data / "grid/s1"))
    GTEST_SKIP() << "GRID s1 not found (set AVP_DATA_DIR or put ../shared/data beside the source)";
  std::vector<fs::path> clips;
  for (const auto& e : fs::directory_iterator(*data / "grid/s1"))
    if (e.path().extension() == ".mpg") clips.push_back(e.path());
  std::sort(clips.begin(), clips.end());
  ASSERT_EQ(clips.size(), 60u);
  std::vector<std::string> train;
  for (int i = 0; i < 60; i += 6) train.push_back(clips[std::size_t(i)].string());  // 10 clips
  std::vector<fs::path> test;
  for (int i = 3; i < 60; i += 6) test.push_back(clips[std::size_t(i)]);  // 10 others

  testing::TempDir dir;
  const PersonalTrackerResult r = TrainPersonalTracker(train, dir.path() / "s1.asm", {});
  EXPECT_EQ(r.frames, 750);
  EXPECT_GE(r.trusted, 700);
  tracking::TrackingOptions personal;
  personal.landmarks.backend = "asm";
  personal.landmarks.model = dir.path() / "s1.asm";
  const eval::TrackerComparison c = eval::CompareTrackers(test, {}, personal);
  std::printf(
      "personal ASM on %d frames of 10 unseen clips: agreement NME %.4f; jitter in the "
      "leading silences %.4f (generic %.4f, %d frame pairs)\n",
      c.frames, c.agreement, c.jitter_b, c.jitter_a, c.still_frames);
  EXPECT_GE(c.frames, 730);      // measured 738: a few frames one of the two loses
  EXPECT_LT(c.agreement, 0.02);  // a generic 300-W ASM is at 0.12 from the truth
  EXPECT_LT(c.jitter_b, c.jitter_a);
}

TEST(PersonalTracker, BadInputsAreNamed) {
  testing::TempDir dir;
  PersonalTrackerOptions options;
  options.backend = "svm";
  EXPECT_THROW(TrainPersonalTracker({"x.mp4"}, dir.path() / "t", options), std::invalid_argument);
  options.backend = "asm";
  EXPECT_THROW(
      TrainPersonalTracker({(dir.path() / "missing.mp4").string()}, dir.path() / "t", options),
      std::runtime_error);
  EXPECT_FALSE(fs::exists(dir.path() / "t"));
}

}  // namespace
}  // namespace avp::personal
