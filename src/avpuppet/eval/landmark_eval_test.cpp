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

TEST(Summarise, MeanMedianAndFailureRate) {
  const ErrorSummary s = Summarise({0.01, 0.03, 0.02, 0.09}, 0.08);
  EXPECT_EQ(s.count, 4);
  EXPECT_NEAR(s.mean, 0.0375, 1e-12);
  EXPECT_NEAR(s.median, 0.025, 1e-12);
  EXPECT_NEAR(s.failure_rate, 0.25, 1e-12);
  EXPECT_EQ(Summarise({}, 0.08).count, 0);
}

TEST(CumulativeErrorSvg, IsAStandaloneSvgWithOneLinePerCurve) {
  const std::string svg = CumulativeErrorSvg({{"ours", {0.01, 0.02}, 3}, {"dlib", {0.03}, 3}}, 0.1);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  std::size_t lines = 0;
  for (std::size_t p = svg.find("<polyline"); p != std::string::npos;
       p = svg.find("<polyline", p + 1))
    ++lines;
  EXPECT_EQ(lines, 2u);
  EXPECT_NE(svg.find(">ours<"), std::string::npos);
}

TEST(FindLabelledImages, NamesTheFolderWithoutAnnotations) {
  try {
    FindLabelledImages({"/nonexistent/faces"});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/faces"), std::string::npos);
  }
}

}  // namespace
}  // namespace avp::eval
