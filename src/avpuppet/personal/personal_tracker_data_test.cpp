// A personal tracker on GRID s1: trained on some clips (labelled by the generic tracker,
// denoised through the articulatory model), compared with the generic tracker on others.
#include "avpuppet/personal/personal_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/core/testing/pass_recorder.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/eval/tracker_comparison.h"
#include "avpuppet/landmarks/asm_model.h"
#include "avpuppet/landmarks/ert_model.h"
#include "avpuppet/personal/speaker_frames.h"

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
  PersonalTrackerOptions options;
  testing::PassRecorder progress;
  options.progress = progress.Hook();
  const PersonalTrackerResult r = TrainPersonalTracker(train, dir.path() / "s1.asm", options);
  EXPECT_EQ(r.frames, 750);
  // Each pass over frames reports them (issue 20): the ten tracking passes, then the training's.
  EXPECT_EQ(progress.Problems(), "");
  const std::vector<std::string> passes = progress.Passes();
  ASSERT_EQ(passes.size(), 11u);
  EXPECT_EQ(passes.front(), "tracking " + fs::path(train.front()).filename().string() + " (1/10)");
  EXPECT_EQ(passes.back(), "training the asm");
  EXPECT_EQ(progress.calls().back().total, r.used);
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

TEST(PersonalTracker, IdealCaseErrorInPixels) {
  // The paper's ideal case (section 2.3): the speaker's model searched on the frames it was
  // trained on, from their labels, at the finest level; the error in pixels of the video.
  const auto data = FindDataDir();
  if (!data || !fs::is_directory(*data / "grid/s1"))
    GTEST_SKIP() << "GRID s1 not found (set AVP_DATA_DIR or put ../shared/data beside the source)";
  std::vector<std::string> clips;
  for (const char* id : {"bbaf2n", "bbal6n", "bbaz4n", "bbbm1s"})
    clips.push_back((*data / "grid/s1" / (std::string(id) + ".mpg")).string());
  SpeakerFramesOptions speaker;
  speaker.keep_crops = true;
  const SpeakerFrames tracked = TrackSpeaker(clips, speaker);
  std::vector<Shape68> labels;
  std::vector<const Image*> crops;
  for (const SpeakerFrame& f : tracked.faces) {
    if (!f.trusted) continue;
    Shape68 s = tracked.model.Reconstruct(f.fit.parameters, f.fit.rotation, f.fit.head_to_image);
    for (Point2& p : s.points) p = p - f.origin;
    labels.push_back(s);
    crops.push_back(&f.crop);
  }
  ASSERT_GE(labels.size(), 280u);
  for (landmarks::ProfileKind kind : {landmarks::ProfileKind::k2D, landmarks::ProfileKind::k1D}) {
    landmarks::AsmTrainingOptions options;
    options.profile = kind;
    options.detector_box_mean = landmarks::ErtModel::Load(landmarks::kDefaultErtModel).MeanShape();
    const landmarks::AsmModel model = landmarks::TrainAsm(
        labels, [&](int k) { return *crops[std::size_t(k)]; }, options);
    std::vector<double> errors;
    for (std::size_t k = 0; k < labels.size(); ++k) {
      const Shape68 found = landmarks::AsmSearch(model, *crops[k], labels[k], 0);
      for (int i = 0; i < kLandmarkCount; ++i) errors.push_back(Distance(found[i], labels[k][i]));
    }
    double mean = 0;
    for (double e : errors) mean += e / double(errors.size());
    std::printf("ideal case, %s profiles, %zu frames of 4 clips: mean %.3f px, median %.3f px\n",
                landmarks::ProfileName(kind), labels.size(), mean, Median(errors));
    EXPECT_LT(mean, 1.0);
  }
}

}  // namespace
}  // namespace avp::personal
