// Detection without faces to find: blank frames, the face choice rules, option checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "avpuppet/detection/face_detector.h"

namespace avp::detection {
namespace {

std::vector<Detection> DetectionsOnBlank(const Image& image) {
  DetectorOptions options;
  return FaceDetector::Create(options)->Detect(image);
}

TEST(IsNearlyUniform, TellsBlankFramesFromPictures) {
  Image grey(64, 48, 3);
  std::fill(grey.data(), grey.data() + grey.stride() * 48, std::uint8_t{128});
  EXPECT_TRUE(IsNearlyUniform(grey));
  EXPECT_TRUE(DetectionsOnBlank(grey).empty());
  Image ramp = grey;
  for (int y = 0; y < ramp.height(); ++y)
    for (int x = 0; x < static_cast<int>(ramp.stride()); ++x)
      ramp.row(y)[x] = static_cast<std::uint8_t>(2 * x / 3);
  EXPECT_FALSE(IsNearlyUniform(ramp));
  EXPECT_TRUE(IsNearlyUniform(Image{}));
}

TEST(FaceChoice, ParsesRulesAndRejectsNonsense) {
  EXPECT_EQ(FaceChoice::Parse("largest").rule, FaceChoice::Rule::kLargest);
  EXPECT_EQ(FaceChoice::Parse("leftmost").rule, FaceChoice::Rule::kLeftmost);
  const FaceChoice p = FaceChoice::Parse("120.5,80");
  EXPECT_EQ(p.rule, FaceChoice::Rule::kNearestPoint);
  EXPECT_DOUBLE_EQ(p.point.x, 120.5);
  EXPECT_DOUBLE_EQ(p.point.y, 80);
  EXPECT_THROW(FaceChoice::Parse("biggest"), std::invalid_argument);
  EXPECT_THROW(FaceChoice::Parse("1,x"), std::invalid_argument);
}

TEST(FaceChoice, PicksByRule) {
  std::vector<Detection> dets = {{{0, 0, 50, 50}, 1.0, DetectorBackend::kHog},
                                 {{200, 0, 80, 80}, 0.5, DetectorBackend::kHog},
                                 {{100, 100, 60, 60}, 0.2, DetectorBackend::kHog}};
  EXPECT_EQ(ChooseFace(dets, FaceChoice::Parse("largest")), 1);
  EXPECT_EQ(ChooseFace(dets, FaceChoice::Parse("leftmost")), 0);
  EXPECT_EQ(ChooseFace(dets, FaceChoice::Parse("rightmost")), 1);
  EXPECT_EQ(ChooseFace(dets, FaceChoice::Parse("130,120")), 2);
  EXPECT_EQ(ChooseFace({}, FaceChoice{}), -1);
}

TEST(DetectorOptions, RejectsBadValues) {
  DetectorOptions o;
  EXPECT_TRUE(o.Check().empty());
  o.hog.upsample = 7;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_THROW(FaceDetector::Create(o), std::invalid_argument);
  EXPECT_THROW(ParseDetectorBackend("mtcnn"), std::invalid_argument);
  EXPECT_EQ(ParseDetectorBackend(ToString(DetectorBackend::kHogThenHaar)),
            DetectorBackend::kHogThenHaar);
}

}  // namespace
}  // namespace avp::detection
