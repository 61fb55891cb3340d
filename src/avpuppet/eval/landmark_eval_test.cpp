#include "avpuppet/eval/landmark_eval.h"

#include <gtest/gtest.h>

#include "avpuppet/core/data_dir.h"

namespace avp::eval {
namespace {

TEST(EvaluateLandmarks, BeatsDlibsDocumentedUseOnHelenTest) {
  const auto data = FindDataDir();
  if (!data) GTEST_SKIP() << "shared data (faces300w/test/helen) not found";
  const auto images = FindLabelledImages({*data / "faces300w" / "test" / "helen"});
  ASSERT_EQ(images.size(), 165u);
  const LandmarkEvalReport r = EvaluateLandmarks(images, {});
  std::printf(
      "helen test: detected %d/%d (dlib %d); mean NME ours %.4f (all), same faces ours %.4f vs "
      "dlib %.4f; median ours %.4f; failure@0.08 ours %.3f\n",
      r.detected, r.images, r.dlib_detected, r.ours.mean, r.ours_same_faces.mean,
      r.dlib_same_faces.mean, r.ours.median, r.ours.failure_rate);
  EXPECT_GT(r.detected, r.dlib_detected);
  EXPECT_GE(r.DetectionRate(), 0.95);
  // On the faces dlib finds, at least as accurate as dlib (its figure here: 0.0235).
  ASSERT_GT(r.ours_same_faces.count, 100);
  EXPECT_LE(r.ours_same_faces.mean, r.dlib_same_faces.mean);
  EXPECT_LT(r.dlib_same_faces.mean, 0.03);
  // The extra faces (turned heads, tight crops) are harder, but mostly not failures.
  EXPECT_LT(r.ours.failure_rate, 0.1);
}

}  // namespace
}  // namespace avp::eval
