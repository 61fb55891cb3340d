// Personal tracker training on inputs it must refuse.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "avpuppet/articulatory/testing/synthetic_face.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/personal/personal_tracker.h"

namespace avp::personal {
namespace {

namespace fs = std::filesystem;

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

// Frames already tracked: a frame it would train on needs its crop, and the frames are judged
// with the options' thresholds on a copy, never in the caller's frames.
TEST(PersonalTracker, TrackedFramesNeedTheirCrops) {
  testing::TempDir dir;
  articulatory::testing::SyntheticOptions synthetic;
  synthetic.frames = 200;
  SpeakerFrames tracked;
  tracked.videos = {"speaker.mp4"};
  for (const articulatory::testing::SyntheticFrame& s :
       articulatory::testing::SyntheticSequence(synthetic)) {
    SpeakerFrame& f = tracked.faces.emplace_back();
    f.frame = tracked.frames++;
    f.confidence = 0.9;
    f.shape = s.observed;
  }
  PersonalTrackerOptions options;
  try {
    TrainPersonalTracker(tracked, dir.path() / "t.asm", options);
    ADD_FAILURE() << "frames without crops were trained on";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("speaker.mp4: frame "), std::string::npos) << e.what();
  }
  EXPECT_EQ(tracked.trusted, 0);
  for (const SpeakerFrame& f : tracked.faces) EXPECT_FALSE(f.trusted);
  options.min_confidence = 0.95;  // no confident frame: too few to judge
  EXPECT_THROW(TrainPersonalTracker(tracked, dir.path() / "t.asm", options), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir.path() / "t.asm"));
}

}  // namespace
}  // namespace avp::personal
