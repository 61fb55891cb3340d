// The CPU morph: weighted deltas added to the base, normals renormalised, and a Morpher that
// restores what it moved before each frame gives the same result as a fresh morph.
#include "avpuppet/gltf/morph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/gltf/gltf_loader.h"
#include "avpuppet/gltf/testing/expect_near.h"
#include "avpuppet/gltf/testing/glb_builder.h"

namespace avp::gltf {
namespace {

using testing::ExpectNear;
using testing::GlbBuilder;

// QuadWithTargets plus normals (0,0,1) and a NORMAL delta on the "dense" target that turns
// vertex 2's normal to +x at weight 1.
AvatarAsset QuadAsset() {
  GlbBuilder b = testing::QuadWithTargets();
  auto& prim = b.json["meshes"][0]["primitives"][0];
  prim["attributes"]["NORMAL"] = b.AddFloats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3");
  prim["targets"][0]["NORMAL"] = b.AddFloats({0, 0, 0, 0, 0, 0, 1, 0, -1, 0, 0, 0}, "VEC3");
  avp::testing::TempDir dir;
  b.WriteGlb(dir / "quad.glb");
  return LoadAvatarAsset(dir / "quad.glb");
}

TEST(Morph, AddsWeightedDeltasAndRenormalisesNormals) {
  const AvatarAsset asset = QuadAsset();
  ASSERT_FALSE(asset.primitives[0].normals_computed);
  const auto out = Morph(asset, std::vector<float>{0.5f, 1.0f, 2.0f});
  const auto& p = out[0].positions;
  ExpectNear(p[0], {0, 0, 0.5f});
  ExpectNear(p[1], {1, 0, 2});
  ExpectNear(p[2], {1, 1, 0.5f});
  ExpectNear(p[3], {0.5f, 1, 0});
  const float s = std::sqrt(0.5f);
  ExpectNear(out[0].normals[2], {s, 0, s});  // (0.5, 0, 0.5) renormalised
  ExpectNear(out[0].normals[0], {0, 0, 1});
}

TEST(Morph, NormalsThatCancelKeepTheBaseNormal) {
  const AvatarAsset asset = QuadAsset();
  const auto out = Morph(asset, std::vector<float>{1.0f, 0, 0});
  ExpectNear(out[0].normals[2], {1, 0, 0});
  // Twice the delta: (0,0,1) + 2 (1,0,-1) = (2,0,-1): flipped through, still unit length.
  const auto flipped = Morph(asset, std::vector<float>{2.0f, 0, 0});
  const Vec3 n = flipped[0].normals[2];
  EXPECT_NEAR(n.x * n.x + n.y * n.y + n.z * n.z, 1.0f, 1e-5f);
}

TEST(Morph, MorpherRestoresWhatItMovedBetweenFrames) {
  const AvatarAsset asset = QuadAsset();
  Morpher morpher(asset);
  std::mt19937 random(7);
  std::uniform_real_distribution<float> weight(-1.0f, 1.0f);
  for (int frame = 0; frame < 50; ++frame) {
    std::vector<float> w = {weight(random), weight(random), weight(random)};
    if (frame % 3 == 0) w[1] = 0;  // targets switching off must leave nothing behind
    if (frame % 5 == 0) w = {0, 0, 0};
    morpher.Apply(w);
    const auto fresh = Morph(asset, w);
    for (std::size_t v = 0; v < 4; ++v) {
      ExpectNear(morpher.positions(0)[v], fresh[0].positions[v], 0);
      ExpectNear(morpher.normals(0)[v], fresh[0].normals[v], 0);
    }
    if (w == std::vector<float>{0, 0, 0}) {
      EXPECT_EQ(morpher.moved_vertices(), 0u);
      for (std::size_t v = 0; v < 4; ++v) {
        ExpectNear(morpher.positions(0)[v], asset.primitives[0].positions[v], 0);
      }
    }
  }
}

TEST(Morph, WeightsByNameStartFromTheDefaults) {
  const AvatarAsset asset = QuadAsset();
  std::vector<std::string> unknown;
  const std::vector<float> w = TargetWeights(asset, {{"zeros", 1.0f}, {"jawOpen", 1.0f}}, &unknown);
  EXPECT_EQ(w, (std::vector<float>{0.0f, 0.5f, 1.0f}));  // "sparse" keeps mesh.weights' 0.5
  EXPECT_EQ(unknown, (std::vector<std::string>{"jawOpen"}));
}

TEST(Morph, WrongNumberOfWeightsIsAnError) {
  const AvatarAsset asset = QuadAsset();
  Morpher morpher(asset);
  EXPECT_THROW(morpher.Apply(std::vector<float>{1.0f}), std::invalid_argument);
}

}  // namespace
}  // namespace avp::gltf
