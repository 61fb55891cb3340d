#include "avpuppet/eval/closure_eval.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avpuppet/articulatory/testing/synthetic_face.h"

namespace avp::eval {
namespace {

namespace at = articulatory::testing;

TEST(ClassifyGridWord, KnowsTheBilabialsOfTheGridGrammar) {
  for (const char* w : {"bin", "blue", "by", "place", "please", "b", "p", "m"})
    EXPECT_EQ(ClassifyGridWord(w), LabialClass::kBilabial) << w;
  for (const char* w : {"four", "five", "seven", "f", "v"})
    EXPECT_EQ(ClassifyGridWord(w), LabialClass::kLabiodental) << w;
  for (const char* w : {"sil", "sp"}) EXPECT_EQ(ClassifyGridWord(w), LabialClass::kSilence);
  for (const char* w : {"lay", "green", "at", "now", "t"})
    EXPECT_EQ(ClassifyGridWord(w), LabialClass::kOther) << w;
}

// A synthetic talker: open-mouthed speech, except that the lips shut for two frames inside
// every bilabial word (and, just after its start, where the closure window begins).
AlignedClip SyntheticClip(int index, std::mt19937& rng) {
  static const char* kWords[] = {"bin", "green", "at", "place", "now", "by", "red", "two"};
  AlignedClip clip;
  clip.name = "clip" + std::to_string(index);
  std::uniform_real_distribution<double> jaw(6.0, 12.0);
  std::normal_distribution<double> noise(0.0, 0.2);
  double t = 0.0;
  int frame = 0;
  for (int w = 0; w < 6; ++w) {
    const char* word = kWords[(index + w) % 8];
    const int frames = 8;
    clip.words.push_back({t, t + frames / 25.0, word});
    for (int k = 0; k < frames; ++k, ++frame) {
      at::TrueArticulation a;
      a.jaw_drop = jaw(rng);
      a.rounding = noise(rng);
      // Closing the lips: the lower lip rises to meet the upper one.
      const bool closure = ClassifyGridWord(word) == LabialClass::kBilabial && (k == 2 || k == 3);
      a.lower_lip_raise = closure ? 0.85 * a.jaw_drop + 4.0 : noise(rng);
      TrackRecord& r = clip.track.emplace_back();
      r.frame = frame;
      r.timestamp_s = frame / 25.0;
      r.success = true;
      const Shape68 head = at::Articulate(a);
      for (int i = 0; i < kLandmarkCount; ++i)
        r.landmarks[i] = {300 + 2 * head[i].x + noise(rng), 200 + 2 * head[i].y + noise(rng)};
    }
    t += frames / 25.0;
  }
  return clip;
}

TEST(EvaluateClosures, FindsTheClosuresThatAreThereAndNoOthers) {
  std::mt19937 rng(3);
  std::vector<AlignedClip> clips;
  std::vector<Shape68> shapes;
  for (int i = 0; i < 8; ++i) {
    clips.push_back(SyntheticClip(i, rng));
    for (const TrackRecord& r : clips.back().track) shapes.push_back(r.landmarks);
  }
  const auto model = articulatory::TrainModel(shapes, {});
  const ClosureReport report = EvaluateClosures(model, clips);
  EXPECT_EQ(report.clips, 8);
  EXPECT_EQ(report.frames, 8 * 48);
  EXPECT_GT(report.model.bilabial_words, 10);
  EXPECT_EQ(report.model.bilabial_closed, report.model.bilabial_words);
  EXPECT_GT(report.model.other_words, 20);
  EXPECT_EQ(report.model.other_closed, 0);
  EXPECT_DOUBLE_EQ(report.model.auc, 1.0);
  EXPECT_NE(FormatClosureReport(report).find("bilabial closed"), std::string::npos);
}

TEST(EvaluateClosures, NeedsTrackedFrames) {
  AlignedClip empty;
  empty.words = {{0.0, 1.0, "bin"}};
  std::vector<Shape68> shapes;
  for (const auto& f : at::SyntheticSequence({.frames = 50})) shapes.push_back(f.observed);
  EXPECT_THROW(EvaluateClosures(articulatory::TrainModel(shapes, {}), {empty}),
               std::invalid_argument);
}

}  // namespace
}  // namespace avp::eval
