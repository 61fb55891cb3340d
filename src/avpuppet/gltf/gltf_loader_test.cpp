// LoadAvatarAsset on small files written by the tests: geometry, morph targets (dense, sparse,
// sparse without a bufferView), target names, node transforms, materials and textures, COLOR_0,
// VRM 0.x and 1.0 expressions and head bones.
#include "avpuppet/gltf/gltf_loader.h"

#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <cmath>
#include <string>
#include <vector>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/gltf/morph.h"
#include "avpuppet/gltf/testing/expect_near.h"
#include "avpuppet/gltf/testing/glb_builder.h"
#include "avpuppet/gltf/vrm.h"

namespace avp::gltf {
namespace {

using testing::ExpectNear;
using testing::GlbBuilder;
using testing::kFloat;
using testing::kUnsignedByte;
using testing::Quad;
using testing::QuadWithTargets;

AvatarAsset LoadGlb(GlbBuilder b, const char* name = "avatar.glb", LoadOptions options = {}) {
  avp::testing::TempDir dir;
  b.WriteGlb(dir / name);
  return LoadAvatarAsset(dir / name, options);
}

// A 2x2 RGBA PNG: red, green / blue, half-transparent white.
std::vector<std::uint8_t> TinyPng() {
  const std::uint8_t pixels[16] = {255, 0, 0,   255, 0,   255, 0,   255,
                                   0,   0, 255, 255, 255, 255, 255, 128};
  std::vector<std::uint8_t> png;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<std::uint8_t>*>(context);
        const auto* bytes = static_cast<const std::uint8_t*>(data);
        out->insert(out->end(), bytes, bytes + size);
      },
      &png, 2, 2, 4, pixels, 8);
  return png;
}

std::string Base64(const std::vector<std::uint8_t>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = std::uint32_t{bytes[i]} << 16 |
                            (i + 1 < bytes.size() ? std::uint32_t{bytes[i + 1]} << 8 : 0) |
                            (i + 2 < bytes.size() ? std::uint32_t{bytes[i + 2]} : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

TEST(GltfLoader, QuadGeometryWithComputedNormals) {
  const AvatarAsset asset = LoadGlb(Quad());
  ASSERT_EQ(asset.primitives.size(), 1u);
  const Primitive& p = asset.primitives[0];
  EXPECT_EQ(p.name, "quad/0");
  EXPECT_EQ(asset.VertexCount(), 4u);
  EXPECT_EQ(asset.TriangleCount(), 2u);
  EXPECT_EQ(p.indices, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_TRUE(p.normals_computed);
  for (const Vec3& n : p.normals) ExpectNear(n, {0, 0, 1});
  EXPECT_TRUE(p.texcoords.empty());
  EXPECT_TRUE(p.colors.empty());
  EXPECT_EQ(p.material, -1);
  EXPECT_TRUE(asset.targets.empty());
  EXPECT_TRUE(asset.expressions.empty());
  EXPECT_FALSE(asset.head.has_value());
  EXPECT_TRUE(asset.landmarks68.empty());
  EXPECT_FALSE(asset.left_eye.has_value());
  EXPECT_EQ(asset.vrm_version, "");
}

TEST(GltfLoader, DenseSparseAndZeroSparseTargetsKeepOnlyMovedVertices) {
  const AvatarAsset asset = LoadGlb(QuadWithTargets());
  ASSERT_EQ(asset.targets.size(), 3u);
  EXPECT_EQ(asset.targets[0].name, "dense");
  EXPECT_EQ(asset.targets[1].name, "sparse");
  EXPECT_EQ(asset.targets[2].name, "zeros");
  EXPECT_EQ(asset.targets[1].default_weight, 0.5f);
  EXPECT_EQ(asset.FindTarget("zeros"), 2);
  EXPECT_EQ(asset.FindTarget("nothing"), -1);
  const auto& morphs = asset.primitives[0].morphs;
  ASSERT_EQ(morphs.size(), 3u);
  EXPECT_EQ(morphs[0].target, 0);
  ASSERT_EQ(morphs[0].moved.size(), 1u);
  EXPECT_EQ(morphs[0].moved[0].vertex, 2u);
  ExpectNear(morphs[0].moved[0].position_delta, {0, 0, 1});
  ASSERT_EQ(morphs[1].moved.size(), 2u);
  EXPECT_EQ(morphs[1].moved[0].vertex, 0u);
  ExpectNear(morphs[1].moved[0].position_delta, {0, 0, 0.5f});  // from the bufferView
  EXPECT_EQ(morphs[1].moved[1].vertex, 1u);
  ExpectNear(morphs[1].moved[1].position_delta, {0, 0, 2});  // the sparse substitution
  ASSERT_EQ(morphs[2].moved.size(), 1u);
  EXPECT_EQ(morphs[2].moved[0].vertex, 3u);
  ExpectNear(morphs[2].moved[0].position_delta, {0.25f, 0, 0});
  ExpectNear(morphs[2].moved[0].normal_delta, {0, 0, 0});  // no NORMAL target
  EXPECT_EQ(asset.MovedVertexCount(0), 1u);
  EXPECT_EQ(asset.MovedVertexCount(1), 2u);
  EXPECT_EQ(asset.MovedVertexCount(2), 1u);
}

TEST(GltfLoader, TargetNamesFromPrimitiveExtrasElseNumbered) {
  GlbBuilder b = QuadWithTargets();
  b.json["meshes"][0].erase("extras");
  AvatarAsset asset = LoadGlb(b);
  EXPECT_EQ(asset.targets[0].name, "target_0");
  EXPECT_EQ(asset.targets[2].name, "target_2");
  b.json["meshes"][0]["primitives"][0]["extras"] = {{"targetNames", {"x", "y", "z"}}};
  asset = LoadGlb(b);
  EXPECT_EQ(asset.targets[1].name, "y");
}

TEST(GltfLoader, NodeTransformsComposeDownTheHierarchy) {
  GlbBuilder b = Quad();
  const double s = std::sqrt(0.5);
  b.json["nodes"] = {
      {{"name", "root"}, {"translation", {1, 2, 3}}, {"scale", {2, 2, 2}}, {"children", {1}}},
      {{"name", "quad"}, {"mesh", 0}, {"rotation", {0, 0, s, s}}, {"translation", {1, 0, 0}}},
      {{"name", "matrix"},
       {"mesh", 0},
       {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1}}}};
  b.json["scenes"] = {{{"nodes", {0, 2}}}};
  const AvatarAsset asset = LoadGlb(b);
  ASSERT_EQ(asset.primitives.size(), 2u);
  EXPECT_EQ(asset.primitives[0].node, 1);
  // (1,0,0) -> rotated 90 degrees about z: (0,1,0) -> + (1,0,0) -> x2 -> + (1,2,3).
  ExpectNear(asset.primitives[0].world_from_mesh.TransformPoint({1, 0, 0}), {3, 4, 3});
  EXPECT_EQ(asset.primitives[1].node, 2);
  ExpectNear(asset.primitives[1].world_from_mesh.TransformPoint({1, 1, 1}), {6, 7, 8});
}

TEST(GltfLoader, StripsAndFansBecomeTrianglesPointsAreSkippedWithAWarning) {
  GlbBuilder b = Quad();
  auto prim = b.json["meshes"][0]["primitives"][0];
  prim.erase("indices");
  prim["mode"] = 6;  // fan over 0 1 2 3
  auto points = prim;
  points["mode"] = 0;
  b.json["meshes"][0]["primitives"] = {prim, points};
  const AvatarAsset asset = LoadGlb(b);
  ASSERT_EQ(asset.primitives.size(), 1u);
  EXPECT_EQ(asset.primitives[0].indices, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  ASSERT_EQ(asset.warnings.size(), 1u);
  EXPECT_NE(asset.warnings[0].find("primitive 1 has mode 0"), std::string::npos);
}

TEST(GltfLoader, MaterialWithEmbeddedPngTexcoordsAndNormalizedByteColours) {
  GlbBuilder b = Quad();
  const std::vector<std::uint8_t> png = TinyPng();
  const int image_view = b.AddView(png.data(), png.size());
  const int uv = b.AddFloats({0, 0, 1, 0, 1, 1, 0, 1}, "VEC2");
  const std::vector<std::uint8_t> rgba = {255, 0, 0,   255, 0,   255, 0,   51,
                                          0,   0, 255, 255, 255, 255, 255, 0};
  const int color_view = b.AddView(rgba.data(), rgba.size());
  const int colors = b.AddAccessor({{"bufferView", color_view},
                                    {"componentType", kUnsignedByte},
                                    {"normalized", true},
                                    {"count", 4},
                                    {"type", "VEC4"}});
  auto& prim = b.json["meshes"][0]["primitives"][0];
  prim["attributes"]["TEXCOORD_0"] = uv;
  prim["attributes"]["COLOR_0"] = colors;
  prim["material"] = 0;
  prim["extras"] = {{"name", "skin"}, {"optional", true}};
  b.json["images"] = {{{"bufferView", image_view}, {"mimeType", "image/png"}, {"name", "tiny"}}};
  b.json["textures"] = {{{"source", 0}}};
  b.json["materials"] = {{{"name", "Skin"},
                          {"pbrMetallicRoughness",
                           {{"baseColorFactor", {0.5, 0.25, 1.0, 0.75}},
                            {"baseColorTexture", {{"index", 0}}},
                            {"metallicFactor", 0.0},
                            {"roughnessFactor", 0.6}}},
                          {"alphaMode", "MASK"},
                          {"alphaCutoff", 0.3},
                          {"doubleSided", true}}};
  const AvatarAsset asset = LoadGlb(b);
  const Primitive& p = asset.primitives[0];
  EXPECT_EQ(p.name, "skin");
  EXPECT_TRUE(p.optional);
  ASSERT_EQ(p.texcoords.size(), 4u);
  EXPECT_FLOAT_EQ(p.texcoords[2].x, 1.0f);
  EXPECT_FLOAT_EQ(p.texcoords[2].y, 1.0f);
  ASSERT_EQ(p.colors.size(), 4u);
  EXPECT_FLOAT_EQ(p.colors[0].x, 1.0f);
  EXPECT_FLOAT_EQ(p.colors[1].y, 1.0f);
  EXPECT_FLOAT_EQ(p.colors[1].w, 0.2f);
  EXPECT_FLOAT_EQ(p.colors[3].w, 0.0f);
  ASSERT_EQ(p.material, 0);
  const Material& m = asset.materials[0];
  EXPECT_EQ(m.name, "Skin");
  EXPECT_FLOAT_EQ(m.base_color_factor.y, 0.25f);
  EXPECT_FLOAT_EQ(m.base_color_factor.w, 0.75f);
  EXPECT_FLOAT_EQ(m.metallic_factor, 0.0f);
  EXPECT_FLOAT_EQ(m.roughness_factor, 0.6f);
  EXPECT_EQ(m.alpha_mode, AlphaMode::kMask);
  EXPECT_FLOAT_EQ(m.alpha_cutoff, 0.3f);
  EXPECT_TRUE(m.double_sided);
  ASSERT_EQ(m.base_color_texture, 0);
  const TextureImage& t = asset.textures[0];
  EXPECT_EQ(t.name, "tiny");
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 2);
  EXPECT_EQ(t.rgba, (std::vector<std::uint8_t>{255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255,
                                               255, 255, 128}));
}

TEST(GltfLoader, GltfWithExternalBufferAndImagesByFileAndDataUri) {
  avp::testing::TempDir dir;
  GlbBuilder b = Quad();
  const std::vector<std::uint8_t> png = TinyPng();
  GlbBuilder::WriteBytes(dir / "skin.png", png);
  b.json["images"] = {{{"uri", "skin.png"}}, {{"uri", "data:image/png;base64," + Base64(png)}}};
  b.json["textures"] = {{{"source", 0}}, {{"source", 1}}};
  b.json["materials"] = {
      {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}, {"alphaMode", "BLEND"}},
      {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}}}};
  b.json["meshes"][0]["primitives"][0]["material"] = 1;
  b.WriteGltf(dir / "avatar.gltf", "avatar.bin");
  const AvatarAsset asset = LoadAvatarAsset(dir / "avatar.gltf");
  ASSERT_EQ(asset.textures.size(), 2u);
  EXPECT_EQ(asset.textures[0].name, "skin.png");
  EXPECT_EQ(asset.textures[0].rgba, asset.textures[1].rgba);
  EXPECT_EQ(asset.textures[1].rgba[15], 128);
  EXPECT_EQ(asset.materials[0].alpha_mode, AlphaMode::kBlend);
  EXPECT_EQ(asset.materials[1].base_color_texture, 1);
  EXPECT_EQ(asset.VertexCount(), 4u);
}

// The shared humanoid quad with two targets (its third dropped) and no names.
GlbBuilder HumanoidQuad() {
  GlbBuilder b = testing::HumanoidQuad();
  b.json["meshes"][0]["primitives"][0]["targets"].erase(2);
  return b;
}

TEST(GltfLoader, Vrm0PresetsMapToVrm1NamesAndHeadBone) {
  GlbBuilder b = HumanoidQuad();
  b.json["extensionsUsed"] = {"VRM"};
  b.json["extensions"]["VRM"] = {
      {"humanoid",
       {{"humanBones", {{{"bone", "hips"}, {"node", 1}}, {{"bone", "head"}, {"node", 2}}}}}},
      {"blendShapeMaster",
       {{"blendShapeGroups",
         {{{"name", "A"},
           {"presetName", "a"},
           {"binds", {{{"mesh", 0}, {"index", 0}, {"weight", 100}}}}},
          {{"name", "Blink_L"},
           {"presetName", "blink_l"},
           {"binds", {{{"mesh", 0}, {"index", 1}, {"weight", 50}}}}},
          {{"name", "Joy"}, {"presetName", "joy"}, {"binds", nlohmann::json::array()}},
          {{"name", "Tongue"},
           {"presetName", "unknown"},
           {"isBinary", true},
           {"binds", {{{"mesh", 0}, {"index", 1}, {"weight", 100}}}}}}}}}};
  const AvatarAsset asset = LoadGlb(b, "avatar.vrm");
  EXPECT_EQ(asset.vrm_version, "0.x");
  ASSERT_EQ(asset.expressions.size(), 4u);
  EXPECT_EQ(asset.expressions[0].name, "aa");
  EXPECT_TRUE(asset.expressions[0].preset);
  EXPECT_EQ(asset.expressions[1].name, "blinkLeft");
  ASSERT_EQ(asset.expressions[1].binds.size(), 1u);
  EXPECT_EQ(asset.expressions[1].binds[0].target, 1);
  EXPECT_FLOAT_EQ(asset.expressions[1].binds[0].weight, 0.5f);
  EXPECT_EQ(asset.expressions[2].name, "happy");
  EXPECT_EQ(asset.expressions[3].name, "Tongue");
  EXPECT_FALSE(asset.expressions[3].preset);
  EXPECT_TRUE(asset.expressions[3].is_binary);
  // No targetNames: the targets are named after the first expression binding them.
  EXPECT_EQ(asset.targets[0].name, "aa");
  EXPECT_EQ(asset.targets[1].name, "blinkLeft");
  ASSERT_TRUE(asset.head.has_value());
  EXPECT_EQ(asset.head->node, 2);
  ExpectNear(asset.head->world_from_head.Translation(), {0, 1.5f, 0});
  const std::vector<float> w = TargetWeights(asset, {{"blinkLeft", 1.0f}, {"Tongue", 0.4f}});
  EXPECT_FLOAT_EQ(w[0], 0.0f);
  EXPECT_FLOAT_EQ(w[1], 0.5f);  // blinkLeft's 0.5; Tongue is binary, 0.4 rounds to off
}

TEST(GltfLoader, Vrm1ExpressionsAndHeadBone) {
  GlbBuilder b = HumanoidQuad();
  b.json["meshes"][0]["extras"] = {{"targetNames", {"jawOpen", "eyeBlinkRight"}}};
  b.json["extensionsUsed"] = {"VRMC_vrm"};
  b.json["extensions"]["VRMC_vrm"] = {
      {"specVersion", "1.0"},
      {"humanoid", {{"humanBones", {{"hips", {{"node", 1}}}, {"head", {{"node", 2}}}}}}},
      {"expressions",
       {{"preset",
         {{"aa", {{"morphTargetBinds", {{{"node", 0}, {"index", 0}, {"weight", 1.0}}}}}},
          {"blinkRight", {{"morphTargetBinds", {{{"node", 0}, {"index", 1}, {"weight", 0.8}}}}}}}},
        {"custom", {{"tongueOut", {{"morphTargetBinds", {{{"node", 0}, {"index", 1}}}}}}}}}}};
  const AvatarAsset asset = LoadGlb(b, "avatar.vrm");
  EXPECT_EQ(asset.vrm_version, "1.0");
  EXPECT_EQ(asset.targets[0].name, "jawOpen");  // targetNames win over the bindings
  const Expression* blink = asset.FindExpression("blinkRight");
  ASSERT_NE(blink, nullptr);
  EXPECT_TRUE(blink->preset);
  ASSERT_EQ(blink->binds.size(), 1u);
  EXPECT_EQ(blink->binds[0].target, 1);
  EXPECT_FLOAT_EQ(blink->binds[0].weight, 0.8f);
  const Expression* tongue = asset.FindExpression("tongueOut");
  ASSERT_NE(tongue, nullptr);
  EXPECT_FALSE(tongue->preset);
  EXPECT_FLOAT_EQ(tongue->binds[0].weight, 1.0f);
  ASSERT_TRUE(asset.head.has_value());
  EXPECT_EQ(asset.head->node, 2);
  ExpectNear(asset.head->world_from_head.Translation(), {0, 1.5f, 0});
  std::vector<std::string> unknown;
  const std::vector<float> w =
      TargetWeights(asset, {{"aa", 0.5f}, {"blinkRight", 1.0f}, {"smile", 1.0f}}, &unknown);
  EXPECT_FLOAT_EQ(w[0], 0.5f);
  EXPECT_FLOAT_EQ(w[1], 0.8f);
  EXPECT_EQ(unknown, (std::vector<std::string>{"smile"}));
}

TEST(GltfLoader, Vrm0PresetNames) {
  EXPECT_EQ(Vrm1PresetName("a"), "aa");
  EXPECT_EQ(Vrm1PresetName("I"), "ih");
  EXPECT_EQ(Vrm1PresetName("u"), "ou");
  EXPECT_EQ(Vrm1PresetName("e"), "ee");
  EXPECT_EQ(Vrm1PresetName("o"), "oh");
  EXPECT_EQ(Vrm1PresetName("blink_r"), "blinkRight");
  EXPECT_EQ(Vrm1PresetName("sorrow"), "sad");
  EXPECT_EQ(Vrm1PresetName("fun"), "relaxed");
  EXPECT_EQ(Vrm1PresetName("lookdown"), "lookDown");
  EXPECT_EQ(Vrm1PresetName("unknown"), "");
}

TEST(GltfLoader, IctStyleExtrasLandmarksAndEyeballs) {
  GlbBuilder b = QuadWithTargets();
  b.json["meshes"][0]["extras"]["landmarks68"] = {
      {{"id", 0}, {"global", 3}, {"primitive", 0}, {"vertex", 3}},
      {{"id", 1}, {"global", 1}, {"primitive", 0}, {"vertex", 1}}};
  b.json["meshes"][0]["extras"]["eyeballs"] = {
      {"left", {{"centre", {0.03, 0.01, 0.08}}, {"forward", {0, 0, 2}}, {"primitives", {0}}}}};
  const AvatarAsset asset = LoadGlb(b);
  ASSERT_EQ(asset.landmarks68.size(), 2u);
  EXPECT_EQ(asset.landmarks68[0].id, 0);
  EXPECT_EQ(asset.landmarks68[0].primitive, 0);
  EXPECT_EQ(asset.landmarks68[0].vertex, 3u);
  ASSERT_TRUE(asset.left_eye.has_value());
  EXPECT_FALSE(asset.right_eye.has_value());
  ExpectNear(asset.left_eye->centre, {0.03f, 0.01f, 0.08f});
  ExpectNear(asset.left_eye->forward, {0, 0, 1});
  EXPECT_EQ(asset.left_eye->primitives, (std::vector<int>{0}));
}

}  // namespace
}  // namespace avp::gltf
