#include "avpuppet/avatar/landmark_retarget.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avp::avatar {
namespace {

// A made-up basis: jawOpen drops the lower lip and chin, mouthClose lifts the lower lip back,
// mouthStretchLeft pulls the left corner out, mouthSmileLeft pulls it out and up.
AvatarLandmarkBasis Basis() {
  AvatarLandmarkBasis b;
  for (int i = 0; i < kLandmarkCount; ++i) b.rest[i] = {double(i % 10), double(i / 10)};
  const auto add = [&](Blendshape s, auto fill) {
    Shape68 d;
    fill(d);
    b.blendshapes.push_back(s);
    b.displacement.push_back(d);
  };
  add(Blendshape::kJawOpen, [](Shape68& d) {
    for (int i = 55; i <= 59; ++i) d[i].y = 10;
    for (int i = 65; i <= 67; ++i) d[i].y = 10;
    for (int i = 5; i <= 11; ++i) d[i].y = 12;
  });
  add(Blendshape::kMouthClose, [](Shape68& d) {
    for (int i = 55; i <= 59; ++i) d[i].y = -8;
    for (int i = 65; i <= 67; ++i) d[i].y = -9;
  });
  add(Blendshape::kMouthStretchLeft, [](Shape68& d) { d[54].x = 5, d[64].x = 4; });
  add(Blendshape::kMouthSmileLeft, [](Shape68& d) { d[54] = {4, -4}, d[64] = {3, -3}; });
  return b;
}

Shape68 Displacement(const LandmarkRetarget& r, const FaceState& state) {
  Shape68 a = r.Landmarks(state), rest = r.Landmarks({});
  for (int i = 0; i < kLandmarkCount; ++i) a[i] = {a[i].x - rest[i].x, a[i].y - rest[i].y};
  return a;
}

TEST(LandmarkRetarget, RecoversTheWeightsThatMadeTheDisplacement) {
  RetargetOptions options;
  options.ridge = 1e-6;
  options.sweeps = 500;
  const LandmarkRetarget r(Basis(), options);
  FaceState truth;
  truth[Blendshape::kJawOpen] = 0.6;
  truth[Blendshape::kMouthClose] = 0.3;
  truth[Blendshape::kMouthSmileLeft] = 0.4;
  FaceState got;
  r.Solve(Displacement(r, truth), {}, got);
  for (const Blendshape b : {Blendshape::kJawOpen, Blendshape::kMouthClose,
                             Blendshape::kMouthStretchLeft, Blendshape::kMouthSmileLeft})
    EXPECT_NEAR(got[b], truth[b], 1e-3) << BlendshapeName(b);
  // Blendshapes outside the basis are left as they were.
  got[Blendshape::kEyeBlinkLeft] = 0.7;
  r.Solve(Displacement(r, truth), {}, got);
  EXPECT_EQ(got[Blendshape::kEyeBlinkLeft], 0.7);
}

TEST(LandmarkRetarget, KeepsWeightsInTheUnitBoxAndTheLipsClosedOnlyOverAnOpenJaw) {
  const LandmarkRetarget r(Basis());
  // The lower lip pulled far up with the chin still: only mouthClose could do it, and it may
  // not exceed jawOpen, which the chin holds near 0.
  Shape68 up;
  for (int i = 55; i <= 59; ++i) up[i].y = -16;
  FaceState s;
  r.Solve(up, {}, s);
  EXPECT_LE(s[Blendshape::kMouthClose], s[Blendshape::kJawOpen] + 1e-12);
  // Far beyond the basis' reach: weights stop at 1, and never go negative.
  Shape68 wide;
  wide[54].x = 50;
  for (int i = 5; i <= 11; ++i) wide[i].y = -30;
  r.Solve(wide, {}, s);
  for (const Blendshape b : r.basis().blendshapes) {
    EXPECT_GE(s[b], 0.0);
    EXPECT_LE(s[b], 1.0);
  }
  EXPECT_EQ(s[Blendshape::kMouthStretchLeft], 1.0);
  EXPECT_EQ(s[Blendshape::kJawOpen], 0.0);
}

TEST(LandmarkRetarget, RefusesABasisWithoutDisplacements) {
  AvatarLandmarkBasis b = Basis();
  b.displacement.pop_back();
  EXPECT_THROW(LandmarkRetarget{b}, std::invalid_argument);
  EXPECT_THROW(LandmarkRetarget{AvatarLandmarkBasis{}}, std::invalid_argument);
}

// A track whose head-frame shapes are a rest plus a lowered lower lip in proportion to jaw1.
TEST(SpeakerLandmarks, RestIsTheClosedFramesMedianAndManipulationsMoveTheShape) {
  std::vector<articulatory::ParamsRecord> track(40);
  std::vector<bool> closed(track.size());
  for (std::size_t f = 0; f < track.size(); ++f) {
    articulatory::ParamsRecord& r = track[f];
    r.success = r.has_landmarks = true;
    const double jaw = f < 8 ? 0.0 : 1.0 + std::sin(double(f));
    r.parameters[articulatory::kJaw1] = jaw;
    for (int i = 0; i < kLandmarkCount; ++i) r.landmarks[i] = {double(i), 100.0 + (i % 7)};
    for (int i = 55; i <= 59; ++i) r.landmarks[i].y += 6 * jaw;
    closed[f] = f < 8;
  }
  const std::optional<SpeakerLandmarks> s = SpeakerLandmarks::FromTrack(track, closed);
  ASSERT_TRUE(s);
  // Identity head_to_image: the head frame is the image frame.
  const Shape68 d0 = *s->Displacement(track[3], track[3].parameters);
  EXPECT_NEAR(d0[57].y, 0.0, 1e-9);
  const Shape68 d = *s->Displacement(track[20], track[20].parameters);
  EXPECT_NEAR(d[57].y, 6 * track[20].parameters[articulatory::kJaw1], 1e-4);
  // jaw1 scaled to 0: the lip back at rest.
  articulatory::Parameters frozen = track[20].parameters;
  frozen[articulatory::kJaw1] = 0;
  EXPECT_NEAR((*s->Displacement(track[20], frozen))[57].y, 0.0, 1e-4);
  // No closed frame, or too few frames: nothing to retarget from.
  EXPECT_FALSE(SpeakerLandmarks::FromTrack(track, std::vector<bool>(track.size(), false)));
  EXPECT_FALSE(SpeakerLandmarks::FromTrack({track.begin(), track.begin() + 10}, closed));
}

}  // namespace
}  // namespace avp::avatar
