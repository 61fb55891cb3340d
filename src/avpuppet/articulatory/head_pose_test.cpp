#include "avpuppet/articulatory/head_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace avp::articulatory {
namespace {

TEST(Similarity2, InvertUndoesApply) {
  const Similarity2 s{1.7, 0.3, 12.0, -4.0};
  const Point2 p{3.5, -8.25};
  const Point2 back = s.Invert(s.Apply(p));
  EXPECT_NEAR(back.x, p.x, 1e-12);
  EXPECT_NEAR(back.y, p.y, 1e-12);
}

TEST(Similarity2, PositiveRollTurnsClockwiseOnScreen) {
  // With y down, a point to the right of the origin moves down under a positive roll.
  const Point2 p = Similarity2{1.0, 0.1, 0.0, 0.0}.Apply({1.0, 0.0});
  EXPECT_GT(p.y, 0.0);
}

TEST(FitSimilarity, RecoversAnExactTransform) {
  const std::vector<Point2> from = {{0, 0}, {10, 0}, {3, 7}, {-4, 2}};
  const Similarity2 truth{2.5, -0.4, 100.0, 50.0};
  std::vector<Point2> to;
  for (const Point2& p : from) to.push_back(truth.Apply(p));
  const Similarity2 fit = FitSimilarity(from, to);
  EXPECT_NEAR(fit.scale, truth.scale, 1e-12);
  EXPECT_NEAR(fit.roll, truth.roll, 1e-12);
  EXPECT_NEAR(fit.tx, truth.tx, 1e-9);
  EXPECT_NEAR(fit.ty, truth.ty, 1e-9);
}

TEST(FitSimilarity, RejectsDegenerateInput) {
  const std::vector<Point2> same = {{1, 1}, {1, 1}};
  const std::vector<Point2> other = {{0, 0}, {1, 0}};
  EXPECT_THROW(FitSimilarity(same, other), std::invalid_argument);
  EXPECT_THROW(FitSimilarity(other, same), std::invalid_argument);
  EXPECT_THROW(FitSimilarity(std::vector<Point2>{{0, 0}}, std::vector<Point2>{{0, 0}}),
               std::invalid_argument);
}

TEST(PoseFromSimilarity, DepthFollowsApparentSize) {
  const Camera camera = Camera::ForImage(640, 480);
  // Eye corners 100 units apart drawn 100 px apart at f = 500 px: Z = 500 * 90 / 100 mm.
  const HeadPose near = PoseFromSimilarity({1.0, 0.0, camera.cx, camera.cy}, 100.0, camera);
  EXPECT_NEAR(near.tz_mm, 450.0, 1e-9);
  EXPECT_NEAR(near.tx_mm, 0.0, 1e-9);
  const HeadPose far = PoseFromSimilarity({0.5, 0.2, camera.cx + 50.0, camera.cy}, 100.0, camera);
  EXPECT_NEAR(far.tz_mm, 900.0, 1e-9);
  EXPECT_NEAR(far.tx_mm, 50.0 * 900.0 / 500.0, 1e-9);
  EXPECT_DOUBLE_EQ(far.rz_rad, 0.2);
}

}  // namespace
}  // namespace avp::articulatory
