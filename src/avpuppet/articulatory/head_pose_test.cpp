#include "avpuppet/articulatory/head_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "avpuppet/articulatory/face_template.h"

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

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The face template seen at `pose` through `camera`.
Shape68 Project(const HeadPose& pose, const Camera& camera) {
  const Rotation3 r = CameraFromHead(pose);
  Shape68 shape;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const Point3& t = kFaceTemplateMm[static_cast<std::size_t>(i)];
    const double x = r[0] * t.x + r[1] * t.y + r[2] * t.z + pose.tx_mm;
    const double y = r[3] * t.x + r[4] * t.y + r[5] * t.z + pose.ty_mm;
    const double z = r[6] * t.x + r[7] * t.y + r[8] * t.z + pose.tz_mm;
    shape[i] = {camera.cx + camera.focal_px * x / z, camera.cy + camera.focal_px * y / z};
  }
  return shape;
}

TEST(HeadPoseEuler, IsOpenFacesXyzOrderAndRoundTrips) {
  HeadPose pose;
  pose.rx_rad = 0.3, pose.ry_rad = -0.5, pose.rz_rad = 0.2;
  const Rotation3 r = CameraFromHead(pose);
  EXPECT_NEAR(r[2], std::sin(pose.ry_rad), 1e-12);  // R(0,2) of Rx Ry Rz
  HeadPose back;
  SetEulerAngles(r, &back);
  EXPECT_NEAR(back.rx_rad, pose.rx_rad, 1e-12);
  EXPECT_NEAR(back.ry_rad, pose.ry_rad, 1e-12);
  EXPECT_NEAR(back.rz_rad, pose.rz_rad, 1e-12);
}

TEST(HeadPoseEuler, SignsAreOpenFaces) {
  const Camera camera = Camera::ForImage(640, 480);
  HeadPose front;
  front.tz_mm = 600.0;
  const Shape68 rest = Project(front, camera);
  HeadPose nod = front, turn = front, roll = front;
  nod.rx_rad = 0.2;
  turn.ry_rad = 0.2;
  roll.rz_rad = 0.2;
  const auto nose_from_eyes = [](const Shape68& s) {
    return Point2{s[30].x - 0.5 * (s[36].x + s[45].x), s[30].y - 0.5 * (s[36].y + s[45].y)};
  };
  // A nod down moves the nose tip down against the eyes; a positive yaw moves it left; a positive
  // roll takes the subject's left eye (on the image's right) down.
  EXPECT_GT(nose_from_eyes(Project(nod, camera)).y, nose_from_eyes(rest).y + 5.0);
  EXPECT_LT(nose_from_eyes(Project(turn, camera)).x, nose_from_eyes(rest).x - 5.0);
  const Shape68 rolled = Project(roll, camera);
  EXPECT_GT(rolled[45].y - rolled[36].y, 5.0);
}

TEST(FitHeadPose, RecoversAKnownPoseExactly) {
  const Camera camera = Camera::ForImage(720, 576);
  for (const auto& [rx, ry, rz] : std::vector<std::array<double, 3>>{{0, 0, 0},
                                                                     {30, 0, 0},
                                                                     {-20, 0, 0},
                                                                     {0, 30, 0},
                                                                     {0, -40, 0},
                                                                     {0, 0, 30},
                                                                     {15, -25, 10}}) {
    HeadPose truth;
    truth.rx_rad = rx * kDeg, truth.ry_rad = ry * kDeg, truth.rz_rad = rz * kDeg;
    truth.tx_mm = 30.0, truth.ty_mm = -20.0, truth.tz_mm = 700.0;
    const HeadPoseFit fit = FitHeadPose(Project(truth, camera), camera);
    EXPECT_TRUE(fit.converged);
    EXPECT_LT(fit.rms_px, 1e-6);
    EXPECT_NEAR(fit.pose.rx_rad, truth.rx_rad, 1e-6) << rx << " " << ry << " " << rz;
    EXPECT_NEAR(fit.pose.ry_rad, truth.ry_rad, 1e-6) << rx << " " << ry << " " << rz;
    EXPECT_NEAR(fit.pose.rz_rad, truth.rz_rad, 1e-6) << rx << " " << ry << " " << rz;
    EXPECT_NEAR(fit.pose.tx_mm, truth.tx_mm, 1e-3);
    EXPECT_NEAR(fit.pose.ty_mm, truth.ty_mm, 1e-3);
    EXPECT_NEAR(fit.pose.tz_mm, truth.tz_mm, 1e-3);
  }
}

TEST(FitHeadPose, PixelNoiseAndAMovingMouthCostUnderADegree) {
  const Camera camera = Camera::ForImage(720, 576);
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    HeadPose truth;
    truth.rx_rad = (trial % 5 - 2) * 8 * kDeg;
    truth.ry_rad = (trial % 7 - 3) * 9 * kDeg;
    truth.rz_rad = (trial % 3 - 1) * 10 * kDeg;
    truth.tz_mm = 650.0;
    Shape68 seen = Project(truth, camera);  // the eye corners about 90 px apart
    for (Point2& p : seen.points) p.x += noise(random), p.y += noise(random);
    for (int i = 48; i < 68; ++i) seen[i].y += 25.0;  // the mouth wide open: no weight
    const HeadPose fit = FitHeadPose(seen, camera).pose;
    worst = std::max({worst, std::abs(fit.rx_rad - truth.rx_rad),
                      std::abs(fit.ry_rad - truth.ry_rad), std::abs(fit.rz_rad - truth.rz_rad)});
  }
  EXPECT_LT(worst, 1.0 * kDeg);
}

TEST(FitHeadPose, RejectsWhatItCannotFit) {
  const Camera camera = Camera::ForImage(640, 480);
  HeadPose front;
  front.tz_mm = 600.0;
  Shape68 shape = Project(front, camera);
  HeadPoseFitOptions options;
  options.weights.fill(0.0);
  EXPECT_THROW(FitHeadPose(shape, camera, options), std::invalid_argument);
  options.weights = kHeadPoseWeights;
  options.weights[3] = -1.0;
  EXPECT_THROW(FitHeadPose(shape, camera, options), std::invalid_argument);
  shape[30].x = std::nan("");
  EXPECT_THROW(FitHeadPose(shape, camera), std::invalid_argument);
  // A mouth point the fit does not use may be anything.
  shape = Project(front, camera);
  shape[60].y = std::nan("");
  EXPECT_NO_THROW(FitHeadPose(shape, camera));
}

}  // namespace
}  // namespace avp::articulatory
