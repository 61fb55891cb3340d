// Agreement and jitter of two landmark tracks, on made-up tracks.
#include <gtest/gtest.h>

#include "avpuppet/eval/track_bench.h"

namespace avp::eval {
namespace {

TEST(CompareTracks, CountsFramesAndAveragesNormalisedDifference) {
  TrackRecord a, b;
  a.success = b.success = true;
  b.landmarks[landmark::kRightEyeOuterCorner] = {0, 0};
  b.landmarks[landmark::kLeftEyeOuterCorner] = {100, 0};
  a.landmarks = b.landmarks;
  for (auto& p : a.landmarks.points) p.x += 3.0;  // 3 px off everywhere: 0.03
  TrackRecord missing;
  const TrackAgreement t = CompareTracks({a, a, missing, a}, {b, b, b, missing});
  EXPECT_EQ(t.frames_compared, 2);
  EXPECT_EQ(t.frames_only_a, 1);
  EXPECT_EQ(t.frames_only_b, 1);
  EXPECT_NEAR(t.mean_normalised_difference, 0.03, 1e-12);
}

TEST(StablePointJitter, IsTheMeanStepOfTheStablePointsOverInterocularDistance) {
  TrackRecord a;
  a.success = true;
  a.landmarks[landmark::kRightEyeOuterCorner] = {0, 0};
  a.landmarks[landmark::kLeftEyeOuterCorner] = {50, 0};
  TrackRecord b = a;
  for (auto& p : b.landmarks.points) p.y += 1.0;  // every point 1 px down
  TrackRecord gone;
  EXPECT_NEAR(StablePointJitter({a, b, gone, a}), 1.0 / 50.0, 1e-12);
  EXPECT_EQ(StablePointJitter({a}), 0.0);
}

}  // namespace
}  // namespace avp::eval
