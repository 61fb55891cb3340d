// FitLikeness on the ICT face: a face made from known identity weights, seen through its own
// landmark vertices (the retargeting's front-view basis, head units), is fitted back to weights
// that make its landmarks match, where the default face's do not.
#include "avpuppet/avatar/likeness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/avatar/landmark_retarget.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/gltf/gltf_loader.h"
#include "avpuppet/gltf/identity.h"

namespace avp::avatar {
namespace {

namespace fs = std::filesystem;

TEST(Likeness, KnownIdentityWeightsAreFoundFromTheLandmarks) {
  const auto data = FindDataDir();
  const fs::path dir = data ? *data / "avatars/ict-face" : fs::path();
  if (!data || !fs::exists(dir / "ict-face-identity.glb")) {
    if (DataRequired()) FAIL() << "avatars/ict-face/ict-face-identity.glb not found";
    GTEST_SKIP() << "avatars/ict-face not found (set AVP_DATA_DIR)";
  }
  const gltf::AvatarAsset face = gltf::LoadAvatarAsset(dir / "ict-face.glb");
  const gltf::AvatarAsset identity = gltf::LoadAvatarAsset(dir / "ict-face-identity.glb");
  ASSERT_EQ(identity.targets.size(), 10u);
  // Mode 0 changes mostly the face's size, which the fit cannot see (a similarity brings the
  // speaker onto the avatar); modes 1 and 2 change its shape.
  const std::vector<float> truth = {1.0f, -2.0f, 1.5f, 0.0f, -0.8f, 0.0f, 0.4f, 0.0f, 0.0f, 0.0f};
  GltfAvatar speaker(gltf::WithIdentity(face, identity, truth), {.paint_face = false});
  const std::optional<AvatarLandmarkBasis> basis = AvatarLandmarkBasis::Measure(speaker);
  ASSERT_TRUE(basis.has_value());

  const LikenessFit fit = FitLikeness(face, identity, basis->rest);
  std::printf("known weights: landmarks %.2f mm apart at rest, %.2f mm fitted; weights",
              fit.rms_before_mm, fit.rms_after_mm);
  for (const float w : fit.weights) std::printf(" %.2f", w);
  std::printf("\n");
  EXPECT_GT(fit.rms_before_mm, 1.0);
  EXPECT_LT(fit.rms_after_mm, 0.4 * fit.rms_before_mm);
  // The modes that change the shape most are found with their sign and at least half their
  // size (the ridge, which takes each mode as N(0, 1), shrinks them).
  EXPECT_NEAR(fit.weights[1], truth[1], 0.75);
  EXPECT_NEAR(fit.weights[2], truth[2], 0.75);
  for (const float w : fit.weights) EXPECT_LE(std::abs(w), 3.0f);
  // The default face fits itself with nothing.
  GltfAvatar itself(face, {.paint_face = false});
  const LikenessFit none = FitLikeness(face, identity, AvatarLandmarkBasis::Measure(itself)->rest);
  EXPECT_LT(none.rms_before_mm, 0.01);
  for (const float w : none.weights) EXPECT_LT(std::abs(w), 0.05f);
}

}  // namespace
}  // namespace avp::avatar
