#include "avpuppet/core/geometry.h"

#include <gtest/gtest.h>

#include <vector>

namespace avp {
namespace {

TEST(Geometry, BoundingBoxIsTight) {
  std::vector<Point2> pts = {{1, 5}, {4, 2}, {3, 9}};
  const Box b = BoundingBox(pts);
  EXPECT_EQ(b, (Box{1, 2, 3, 7}));
}

TEST(Geometry, IouOfIdenticalDisjointAndHalfOverlappingBoxes) {
  const Box a{0, 0, 10, 10};
  EXPECT_DOUBLE_EQ(IntersectionOverUnion(a, a), 1.0);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion(a, {20, 20, 5, 5}), 0.0);
  EXPECT_NEAR(IntersectionOverUnion(a, {5, 0, 10, 10}), 50.0 / 150.0, 1e-12);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion(a, {}), 0.0);
}

TEST(Geometry, NormalisedErrorDividesByOuterEyeCornerDistance) {
  Shape68 ref;
  for (int i = 0; i < kLandmarkCount; ++i) ref[i] = {static_cast<double>(i), 0.0};
  ref[landmark::kRightEyeOuterCorner] = {0, 0};
  ref[landmark::kLeftEyeOuterCorner] = {50, 0};
  Shape68 est = ref;
  for (auto& p : est.points) p.y += 2.0;  // every point 2 px off
  EXPECT_NEAR(MeanPointDistance(est, ref), 2.0, 1e-12);
  EXPECT_NEAR(NormalisedMeanError(est, ref), 2.0 / 50.0, 1e-12);
}

TEST(Geometry, ScaleTranslationFitRecoversAKnownTransform) {
  std::vector<Point2> model = {{0, 0}, {1, 0}, {0, 1}, {0.3, 0.8}};
  std::vector<Point2> observed;
  for (const Point2& p : model) observed.push_back(Point2{12, -4} + 37.5 * p);
  const ScaleTranslation fit = FitScaleTranslation(model, observed);
  EXPECT_NEAR(fit.scale, 37.5, 1e-9);
  EXPECT_NEAR(fit.translation.x, 12, 1e-9);
  EXPECT_NEAR(fit.translation.y, -4, 1e-9);
}

TEST(Geometry, AdjustBoxShiftsCentreAndScalesAboutIt) {
  const Box b = AdjustBox({10, 20, 100, 50}, {0.1, -0.2, 2.0, 0.5});
  EXPECT_NEAR(b.Center().x, 60 + 10, 1e-12);
  EXPECT_NEAR(b.Center().y, 45 - 10, 1e-12);
  EXPECT_NEAR(b.width, 200, 1e-12);
  EXPECT_NEAR(b.height, 25, 1e-12);
}

}  // namespace
}  // namespace avp

namespace avp {
namespace {

TEST(Geometry, BoxMatchesShapeNeedsCentreInsideAndSimilarSize) {
  Shape68 truth;
  for (int i = 0; i < kLandmarkCount; ++i)
    truth[i] = {100.0 + (i % 10) * 10.0, 100.0 + (i / 10) * 15.0};  // extent 90 x 90
  EXPECT_TRUE(BoxMatchesShape({100, 100, 90, 90}, truth));
  EXPECT_FALSE(BoxMatchesShape({300, 100, 90, 90}, truth));  // elsewhere
  EXPECT_FALSE(BoxMatchesShape({130, 130, 20, 20}, truth));  // far too small
  EXPECT_FALSE(BoxMatchesShape({0, 0, 300, 300}, truth));    // far too large
}

}  // namespace
}  // namespace avp
