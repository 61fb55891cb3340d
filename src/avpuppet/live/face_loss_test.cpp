#include "avpuppet/live/face_loss.h"

#include <gtest/gtest.h>

namespace avp::live {
namespace {

FaceState Speaking() {
  FaceState s;
  s[Blendshape::kJawOpen] = 0.6;
  s[Blendshape::kMouthClose] = 0.1;
  s.head.ry = 0.3;
  s.head.tx = 12.0;
  s.left_eye.yaw = 0.2;
  s.tongue.tb = -0.5;
  return s;
}

TEST(FaceLossTest, AFaceIsShownAsMeasured) {
  FaceLoss loss;
  EXPECT_EQ(loss.Next(0.0, Speaking()), Speaking());
  EXPECT_FALSE(loss.lost());
}

TEST(FaceLossTest, ALostFaceIsHeldThenEasesToNeutralAndComesBackSmoothly) {
  const FaceLossOptions options{.hold_s = 0.5, .ease_s = 1.0, .return_s = 0.2};
  FaceLoss loss(options);
  const double dt = 0.04;
  double t = 0.0;
  loss.Next(t, Speaking());
  // Held for 0.5 s.
  for (t = dt; t <= 0.5 + 1e-9; t += dt) {
    EXPECT_EQ(loss.Next(t, std::nullopt), Speaking()) << t;
    EXPECT_TRUE(loss.lost());
  }
  // Then eases: every value moves towards 0 and never past it.
  double jaw = Speaking()[Blendshape::kJawOpen], yaw = Speaking().head.ry;
  for (; t <= 1.5 + 1e-9; t += dt) {
    const FaceState s = loss.Next(t, std::nullopt);
    EXPECT_LT(s[Blendshape::kJawOpen], jaw + 1e-12) << t;
    EXPECT_GE(s[Blendshape::kJawOpen], 0.0);
    EXPECT_LT(s.head.ry, yaw + 1e-12);
    jaw = s[Blendshape::kJawOpen];
    yaw = s.head.ry;
  }
  // Neutral once the ease is over (lost at 0.04 s: 1.54 s): exactly the default face state.
  t = 1.56;
  EXPECT_EQ(loss.Next(t, std::nullopt), FaceState{});
  EXPECT_EQ(loss.Next(t + 5.0, std::nullopt), FaceState{});
  // Back: half way after 0.1 s, as measured after 0.2 s.
  t += 5.0 + dt;
  const FaceState first = loss.Next(t, Speaking());
  EXPECT_FALSE(loss.lost());
  EXPECT_EQ(first, FaceState{});  // the ease back starts where the avatar is
  const FaceState half = loss.Next(t + 0.1, Speaking());
  EXPECT_NEAR(half[Blendshape::kJawOpen], 0.3, 1e-9);
  EXPECT_NEAR(half.head.tx, 6.0, 1e-9);
  EXPECT_NEAR(half.tongue.tb, -0.25, 1e-9);
  EXPECT_EQ(loss.Next(t + 0.2, Speaking()), Speaking());
}

TEST(FaceLossTest, AShortLossEasesBackFromTheHeldState) {
  FaceLoss loss;
  loss.Next(0.0, Speaking());
  EXPECT_EQ(loss.Next(0.04, std::nullopt), Speaking());
  FaceState other = Speaking();
  other[Blendshape::kJawOpen] = 0.2;
  const FaceState back = loss.Next(0.08, other);
  EXPECT_EQ(back, Speaking());  // starts at what was shown
  EXPECT_NEAR(loss.Next(0.18, other)[Blendshape::kJawOpen], 0.4, 1e-9);
}

TEST(FaceLossTest, BeforeAnyFaceTheAvatarIsNeutral) {
  FaceLoss loss;
  EXPECT_EQ(loss.Next(0.0, std::nullopt), FaceState{});
  EXPECT_EQ(loss.Next(3.0, std::nullopt), FaceState{});
}

TEST(FaceLossTest, BlendIsLinearInEveryValue) {
  const FaceState a = Speaking();
  const FaceState b{};
  EXPECT_EQ(Blend(a, b, 0.0), a);
  EXPECT_EQ(Blend(a, b, 1.0), b);
  const FaceState m = Blend(a, b, 0.25);
  EXPECT_NEAR(m[Blendshape::kMouthClose], 0.075, 1e-12);
  EXPECT_NEAR(m.left_eye.yaw, 0.15, 1e-12);
}

}  // namespace
}  // namespace avp::live
