// Identity modes baked into an asset: weighted deltas added to the rest, normals renormalised,
// the eyeballs' centres moved with their vertices, and layouts that do not match refused.
#include "avpuppet/gltf/identity.h"

#include <gtest/gtest.h>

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

AvatarAsset Load(GlbBuilder b, const char* name) {
  avp::testing::TempDir dir;
  b.WriteGlb(dir / name);
  return LoadAvatarAsset(dir / name);
}

// The face: the quad with its three expression targets and an eyeball made of its primitive.
AvatarAsset Face() {
  GlbBuilder b = testing::QuadWithTargets();
  b.json["meshes"][0]["extras"]["eyeballs"] = {
      {"left", {{"centre", {0.5, 0.5, 0}}, {"forward", {0, 0, 1}}, {"primitives", {0}}}}};
  return Load(b, "face.glb");
}

// Two identity modes on the same quad: one widens it (vertices 1 and 2 by +1 in x), one lifts
// vertex 0 by 2 in z.
AvatarAsset Identity() {
  GlbBuilder b = testing::Quad();
  const int wide = b.AddFloats({0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0}, "VEC3");
  const int lift = b.AddFloats({0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0}, "VEC3");
  b.json["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", wide}}, {{"POSITION", lift}}};
  b.json["meshes"][0]["extras"] = {{"targetNames", {"identity000", "identity001"}}};
  return Load(b, "face-identity.glb");
}

TEST(Identity, WeightedModesAreBakedIntoTheRestAndTheExpressionsStay) {
  const AvatarAsset face = Face();
  const AvatarAsset identity = Identity();
  EXPECT_EQ(IdentityLayoutMismatch(face, identity), "");
  const AvatarAsset shaped = WithIdentity(face, identity, std::vector<float>{0.5f, -1.0f});
  const std::vector<Vec3>& p = shaped.primitives[0].positions;
  ExpectNear(p[0], {0, 0, -2});
  ExpectNear(p[1], {1.5f, 0, 0});
  ExpectNear(p[2], {1.5f, 1, 0});
  ExpectNear(p[3], {0, 1, 0});
  // The eyeball (here the whole quad) moves by its vertices' mean displacement.
  ExpectNear(shaped.left_eye->centre, {0.5f + 0.25f, 0.5f, -0.5f});
  // The expression targets are the face's, untouched.
  ASSERT_EQ(shaped.targets.size(), face.targets.size());
  EXPECT_EQ(shaped.primitives[0].morphs.size(), face.primitives[0].morphs.size());
  // Zero weights give the face back.
  const AvatarAsset same = WithIdentity(face, identity, std::vector<float>{0.0f, 0.0f});
  for (std::size_t v = 0; v < p.size(); ++v)
    ExpectNear(same.primitives[0].positions[v], face.primitives[0].positions[v]);
}

TEST(Identity, AnotherLayoutOrWeightCountIsRefused) {
  const AvatarAsset face = Face();
  GlbBuilder other = testing::Quad();
  other.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] =
      other.AddFloats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 2, 0}, "VEC3");
  const AvatarAsset five = Load(other, "five-identity.glb");
  const std::string mismatch = IdentityLayoutMismatch(face, five);
  EXPECT_NE(mismatch.find("five-identity.glb cannot shape face.glb"), std::string::npos)
      << mismatch;
  EXPECT_NE(mismatch.find("5 vertices against 4"), std::string::npos) << mismatch;
  EXPECT_THROW(WithIdentity(face, five, std::vector<float>{}), std::invalid_argument);
  EXPECT_THROW(WithIdentity(face, Identity(), std::vector<float>{1.0f}), std::invalid_argument);
}

}  // namespace
}  // namespace avp::gltf
