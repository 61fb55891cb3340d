// The 300-W error summary, the CED figure and input checks, without images.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "avpuppet/eval/landmark_eval.h"

namespace avp::eval {
namespace {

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
