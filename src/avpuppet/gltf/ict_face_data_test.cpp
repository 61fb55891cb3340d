// LoadAvatarAsset and the morph on the real ICT face (../shared/data/avatars/ict-face), checked
// against the figures of its README.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/gltf/gltf_loader.h"
#include "avpuppet/gltf/morph.h"

namespace avp::gltf {
namespace {

namespace fs = std::filesystem;

fs::path IctDir() {
  const auto data = avp::FindDataDir();
  return data ? *data / "avatars" / "ict-face" : fs::path();
}

#define AVP_REQUIRE_ICT(dir)                                                         \
  const fs::path dir = IctDir();                                                     \
  if (dir.empty()) {                                                                 \
    GTEST_SKIP() << "shared data folder not found (set AVP_DATA_DIR or place it at " \
                    "../shared/data beside the source tree)";                        \
  }

// The README's 53 target names, in file order.
const std::vector<std::string> kTargetNames = {
    "browDown_L",       "browDown_R",       "browInnerUp_L",  "browInnerUp_R",   "browOuterUp_L",
    "browOuterUp_R",    "cheekPuff_L",      "cheekPuff_R",    "cheekSquint_L",   "cheekSquint_R",
    "eyeBlink_L",       "eyeBlink_R",       "eyeLookDown_L",  "eyeLookDown_R",   "eyeLookIn_L",
    "eyeLookIn_R",      "eyeLookOut_L",     "eyeLookOut_R",   "eyeLookUp_L",     "eyeLookUp_R",
    "eyeSquint_L",      "eyeSquint_R",      "eyeWide_L",      "eyeWide_R",       "jawForward",
    "jawLeft",          "jawOpen",          "jawRight",       "mouthClose",      "mouthDimple_L",
    "mouthDimple_R",    "mouthFrown_L",     "mouthFrown_R",   "mouthFunnel",     "mouthLeft",
    "mouthLowerDown_L", "mouthLowerDown_R", "mouthPress_L",   "mouthPress_R",    "mouthPucker",
    "mouthRight",       "mouthRollLower",   "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper",
    "mouthSmile_L",     "mouthSmile_R",     "mouthStretch_L", "mouthStretch_R",  "mouthUpperUp_L",
    "mouthUpperUp_R",   "noseSneer_L",      "noseSneer_R"};

class IctFace : public ::testing::Test {
 protected:
  // Loaded once for the whole suite: 12 MB, 53 targets.
  static const AvatarAsset& Asset(const fs::path& dir) {
    static const AvatarAsset asset =
        LoadAvatarAsset(dir / "ict-face.glb", LoadOptions{.require_targets = true});
    return asset;
  }
};

TEST_F(IctFace, GeometryMatchesTheReadme) {
  AVP_REQUIRE_ICT(dir);
  const AvatarAsset& asset = Asset(dir);
  EXPECT_TRUE(asset.warnings.empty()) << asset.warnings.front();
  ASSERT_EQ(asset.primitives.size(), 21u);
  EXPECT_EQ(asset.VertexCount(), 29230u);
  EXPECT_EQ(asset.TriangleCount(), 52220u);
  EXPECT_EQ(asset.primitives[0].name, "Face");
  EXPECT_EQ(asset.primitives[0].positions.size(), 9409u);
  EXPECT_EQ(asset.primitives[6].name, "Teeth");
  for (const Primitive& p : asset.primitives) {
    EXPECT_FALSE(p.normals_computed) << p.name;
    EXPECT_EQ(p.texcoords.size(), p.positions.size()) << p.name;
    // The node has no transform.
    EXPECT_EQ(p.world_from_mesh.m, Mat4{}.m) << p.name;
  }
  // Nose tip (source vertex 4841, in the Face primitive) at (0, -0.0213, 0.1287) m.
  const Vec3 nose = asset.primitives[0].positions[4841];
  EXPECT_NEAR(nose.x, 0.0f, 1e-4f);
  EXPECT_NEAR(nose.y, -0.0213f, 1e-4f);
  EXPECT_NEAR(nose.z, 0.1287f, 1e-4f);
}

TEST_F(IctFace, MaterialsAlphaModesAndLashColours) {
  AVP_REQUIRE_ICT(dir);
  const AvatarAsset& asset = Asset(dir);
  ASSERT_EQ(asset.materials.size(), 12u);
  const auto material_of = [&](int primitive) -> const Material& {
    return asset.materials[static_cast<std::size_t>(
        asset.primitives[static_cast<std::size_t>(primitive)].material)];
  };
  EXPECT_EQ(material_of(0).name, "Skin");
  EXPECT_EQ(material_of(0).alpha_mode, AlphaMode::kOpaque);
  EXPECT_NEAR(material_of(0).base_color_factor.x, 0.7454f, 1e-4f);
  EXPECT_FLOAT_EQ(material_of(0).roughness_factor, 0.55f);
  EXPECT_FLOAT_EQ(material_of(0).metallic_factor, 0.0f);
  // Primitives 0-10 opaque, 11-20 (cornea, lacrimal fluid, eye blend, occlusion, lashes) BLEND.
  for (int i = 0; i < 21; ++i) {
    EXPECT_EQ(material_of(i).alpha_mode, i < 11 ? AlphaMode::kOpaque : AlphaMode::kBlend) << i;
    // The overlays are optional; lashes and everything opaque are not.
    EXPECT_EQ(asset.primitives[static_cast<std::size_t>(i)].optional, i >= 11 && i <= 18) << i;
  }
  EXPECT_EQ(material_of(11).name, "Cornea");
  EXPECT_EQ(material_of(19).name, "Eyelashes");
  EXPECT_TRUE(material_of(19).double_sided);
  EXPECT_FALSE(material_of(0).double_sided);
  EXPECT_FLOAT_EQ(material_of(19).base_color_factor.w, 0.5f);
  EXPECT_TRUE(asset.textures.empty());
  for (int i = 0; i < 21; ++i) {
    const Primitive& p = asset.primitives[static_cast<std::size_t>(i)];
    if (i == 19 || i == 20) {
      ASSERT_EQ(p.colors.size(), p.positions.size()) << i;
      const auto [low, high] = std::minmax_element(
          p.colors.begin(), p.colors.end(), [](const Vec4& a, const Vec4& b) { return a.w < b.w; });
      EXPECT_FLOAT_EQ(low->w, 0.0f);   // the tips
      EXPECT_FLOAT_EQ(high->w, 1.0f);  // the roots
      EXPECT_FLOAT_EQ(p.colors[0].x, 1.0f);
    } else {
      EXPECT_TRUE(p.colors.empty()) << i;
    }
  }
}

TEST_F(IctFace, TargetsInOrderWithTheReadmesMovedVertexCounts) {
  AVP_REQUIRE_ICT(dir);
  const AvatarAsset& asset = Asset(dir);
  ASSERT_EQ(asset.targets.size(), kTargetNames.size());
  for (std::size_t i = 0; i < kTargetNames.size(); ++i) {
    EXPECT_EQ(asset.targets[i].name, kTargetNames[i]);
    EXPECT_EQ(asset.targets[i].default_weight, 0.0f);
  }
  EXPECT_EQ(asset.MovedVertexCount(asset.FindTarget("jawOpen")), 19020u);
  EXPECT_EQ(asset.MovedVertexCount(asset.FindTarget("mouthClose")), 4835u);
  EXPECT_EQ(asset.MovedVertexCount(asset.FindTarget("eyeBlink_L")), 5904u);
  EXPECT_EQ(asset.MovedVertexCount(asset.FindTarget("browDown_L")), 5577u);
  EXPECT_EQ(asset.MovedVertexCount(asset.FindTarget("noseSneer_R")), 9721u);
  EXPECT_EQ(asset.MovedVertexCount(asset.FindTarget("eyeWide_R")), 2537u);
  // eyeLook* move the lids, not the eyeballs (README "Eyes"): no sclera or iris vertex moves.
  for (std::size_t p = 7; p <= 10; ++p) {
    for (const TargetDeltas& d : asset.primitives[p].morphs) {
      const std::string& name = asset.targets[static_cast<std::size_t>(d.target)].name;
      if (name.rfind("eyeLook", 0) != 0) continue;
      for (const TargetDeltas::MovedVertex& m : d.moved) {
        const Vec3& v = m.position_delta;
        EXPECT_LT(std::hypot(v.x, v.y, v.z), 1e-5f) << asset.primitives[p].name << " " << name;
      }
    }
  }
  EXPECT_TRUE(asset.expressions.empty());
  EXPECT_EQ(asset.vrm_version, "");
  EXPECT_FALSE(asset.head.has_value());
}

TEST_F(IctFace, LandmarksAndEyeballs) {
  AVP_REQUIRE_ICT(dir);
  const AvatarAsset& asset = Asset(dir);
  ASSERT_EQ(asset.landmarks68.size(), 68u);
  for (int i = 0; i < 68; ++i) {
    EXPECT_EQ(asset.landmarks68[static_cast<std::size_t>(i)].id, i);
    EXPECT_EQ(asset.landmarks68[static_cast<std::size_t>(i)].primitive, 0);
  }
  EXPECT_EQ(asset.landmarks68[30].vertex, 4857u);
  // Point 0 is the subject's right jaw end (x < 0), point 16 the left.
  EXPECT_LT(asset.primitives[0].positions[asset.landmarks68[0].vertex].x, 0.0f);
  EXPECT_GT(asset.primitives[0].positions[asset.landmarks68[16].vertex].x, 0.0f);
  ASSERT_TRUE(asset.left_eye.has_value());
  ASSERT_TRUE(asset.right_eye.has_value());
  EXPECT_NEAR(asset.left_eye->centre.x, 0.0316f, 1e-4f);
  EXPECT_NEAR(asset.left_eye->centre.y, 0.0139f, 1e-4f);
  EXPECT_NEAR(asset.left_eye->centre.z, 0.0777f, 1e-4f);
  EXPECT_NEAR(asset.right_eye->centre.x, -0.0316f, 1e-4f);
  EXPECT_GT(asset.left_eye->forward.z, 0.99f);
  EXPECT_EQ(asset.left_eye->primitives, (std::vector<int>{7, 8, 11}));
  EXPECT_EQ(asset.right_eye->primitives, (std::vector<int>{9, 10, 12}));
}

TEST_F(IctFace, JawOpenDropsTheChinAndLeavesTheUpperTeeth) {
  AVP_REQUIRE_ICT(dir);
  const AvatarAsset& asset = Asset(dir);
  Morpher morpher(asset);
  morpher.Apply(TargetWeights(asset, {{"jawOpen", 1.0f}}));
  const std::uint32_t chin = asset.landmarks68[8].vertex;
  const Vec3 before = asset.primitives[0].positions[chin];
  const Vec3 after = morpher.positions(0)[chin];
  const float drop_cm = 100.0f * (before.y - after.y);
  EXPECT_GT(drop_cm, 1.0f);
  EXPECT_LT(drop_cm, 5.0f);
  EXPECT_LT(std::fabs(after.x - before.x), 0.002f);  // straight down, not sideways
  // The teeth: the top tenth (the upper teeth's crowns and roots) stays put, the bottom tenth
  // (the lower teeth) goes down with the jaw.
  const Primitive& teeth = asset.primitives[6];
  std::vector<float> heights;
  for (const Vec3& p : teeth.positions) heights.push_back(p.y);
  std::sort(heights.begin(), heights.end());
  const float low = heights[heights.size() / 10], high = heights[heights.size() * 9 / 10];
  float upper_moved = 0, lower_drop_min = 1;
  for (std::size_t v = 0; v < teeth.positions.size(); ++v) {
    const Vec3 a = teeth.positions[v], b = morpher.positions(6)[v];
    if (a.y >= high) {
      upper_moved = std::max(upper_moved, std::hypot(b.x - a.x, b.y - a.y, b.z - a.z));
    }
    if (a.y <= low) lower_drop_min = std::min(lower_drop_min, a.y - b.y);
  }
  EXPECT_EQ(upper_moved, 0.0f);
  EXPECT_GT(lower_drop_min, 0.005f);
  // Normals stay unit length.
  for (const Vec3& n : morpher.normals(0)) {
    ASSERT_NEAR(n.x * n.x + n.y * n.y + n.z * n.z, 1.0f, 1e-4f);
  }
}

TEST_F(IctFace, IdentityGlbHasTenDenseTargets) {
  AVP_REQUIRE_ICT(dir);
  const AvatarAsset identity = LoadAvatarAsset(dir / "ict-face-identity.glb");
  ASSERT_EQ(identity.targets.size(), 10u);
  EXPECT_EQ(identity.VertexCount(), 29230u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(identity.targets[static_cast<std::size_t>(i)].name, "identity00" + std::to_string(i));
    // Identity modes move (nearly) every vertex.
    EXPECT_GT(identity.MovedVertexCount(i), 29230u * 9 / 10) << i;
  }
  for (const Primitive& p : identity.primitives) EXPECT_EQ(p.morphs.size(), 10u) << p.name;
  EXPECT_EQ(identity.landmarks68.size(), 68u);
}

}  // namespace
}  // namespace avp::gltf
