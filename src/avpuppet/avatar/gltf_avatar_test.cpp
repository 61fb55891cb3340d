// GltfAvatar on tiny GLB / VRM files written by the tests: which targets each ARKit blendshape
// drives, the VRM preset fallback and its warning, head motion about the pivot, the parts'
// materials.
#include "avpuppet/avatar/gltf_avatar.h"

#include <gtest/gtest.h>

#include <cmath>

#include "avpuppet/avatar/head.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/gltf/testing/glb_builder.h"

namespace avp::avatar {
namespace {

using gltf::testing::GlbBuilder;

std::unique_ptr<GltfAvatar> LoadGlb(GlbBuilder b, const char* name) {
  avp::testing::TempDir dir;
  b.WriteGlb(dir / name);
  return GltfAvatar::Load(dir / name);
}

// The unit quad with one target per name, target i moving vertex 2 by (0, 0, i + 1).
GlbBuilder QuadWithNamedTargets(const std::vector<std::string>& names) {
  GlbBuilder b = gltf::testing::Quad();
  auto& mesh = b.json["meshes"][0];
  mesh["primitives"][0]["targets"] = nlohmann::json::array();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const int delta =
        b.AddFloats({0, 0, 0, 0, 0, 0, 0, 0, static_cast<float>(i + 1), 0, 0, 0}, "VEC3");
    mesh["primitives"][0]["targets"].push_back({{"POSITION", delta}});
  }
  mesh["extras"] = {{"targetNames", names}};
  return b;
}

FaceState With(std::initializer_list<std::pair<Blendshape, double>> weights) {
  FaceState s;
  for (const auto& [b, w] : weights) s.blendshapes[static_cast<std::size_t>(b)] = w;
  return s;
}

float WeightOf(const GltfAvatar& avatar, const char* target) {
  const int t = avatar.asset().FindTarget(target);
  EXPECT_GE(t, 0) << target;
  return t < 0 ? -1.0f : avatar.weights()[static_cast<std::size_t>(t)];
}

TEST(GltfAvatar, ArkitNamesDriveTargetsInArkitOrIctSpellingCaseInsensitively) {
  auto avatar =
      LoadGlb(QuadWithNamedTargets({"jawOpen", "EYEBLINKLEFT", "eyeBlink_R", "browInnerUp_L",
                                    "browInnerUp_R", "cheekPuffLeft", "cheekPuffRight"}),
              "arkit.glb");
  avatar->Pose(With({{Blendshape::kJawOpen, 0.25},
                     {Blendshape::kEyeBlinkLeft, 0.5},
                     {Blendshape::kEyeBlinkRight, 0.75},
                     {Blendshape::kBrowInnerUp, 1.0},
                     {Blendshape::kCheekPuff, 0.5}}));
  EXPECT_FLOAT_EQ(WeightOf(*avatar, "jawOpen"), 0.25f);
  EXPECT_FLOAT_EQ(WeightOf(*avatar, "EYEBLINKLEFT"), 0.5f);
  EXPECT_FLOAT_EQ(WeightOf(*avatar, "eyeBlink_R"), 0.75f);
  EXPECT_FLOAT_EQ(WeightOf(*avatar, "browInnerUp_L"), 1.0f);
  EXPECT_FLOAT_EQ(WeightOf(*avatar, "browInnerUp_R"), 1.0f);
  EXPECT_FLOAT_EQ(WeightOf(*avatar, "cheekPuffLeft"), 0.5f);
  EXPECT_FLOAT_EQ(WeightOf(*avatar, "cheekPuffRight"), 0.5f);
  // The morph reaches the mesh: vertex 2 moves by sum(weight_i * (i + 1)) in z.
  ASSERT_EQ(avatar->parts().size(), 1u);
  const float z = avatar->parts()[0].mesh.vertices[2].position[2];
  EXPECT_NEAR(z, 0.25f * 1 + 0.5f * 2 + 0.75f * 3 + 1.0f * 4 + 1.0f * 5 + 0.5f * 6 + 0.5f * 7,
              1e-5f);
  // 52 less jawOpen, both blinks, browInnerUp and cheekPuff.
  EXPECT_EQ(avatar->missing_warning().rfind("arkit.glb: no targets for 47 of 52 ARKit "
                                            "blendshapes: browDownLeft, browDownRight, "
                                            "browOuterUpLeft",
                                            0),
            0u)
      << avatar->missing_warning();
  // Back to neutral: nothing left over.
  avatar->Pose({});
  EXPECT_NEAR(avatar->parts()[0].mesh.vertices[2].position[2], 0.0f, 1e-6f);
}

TEST(GltfAvatar, GazeDrivesEyeLookTargetsWithoutEyeballs) {
  auto avatar = LoadGlb(QuadWithNamedTargets({"eyeLookOutLeft", "eyeLookInLeft", "eyeLookInRight",
                                              "eyeLookUpLeft", "eyeLookDownRight"}),
                        "eyes.glb");
  FaceState s;
  s.left_eye.yaw = s.right_eye.yaw = 0.26;  // towards the subject's left, half of 30 degrees
  s.left_eye.pitch = 0.52;
  s.right_eye.pitch = -0.52;
  avatar->Pose(s);
  EXPECT_NEAR(WeightOf(*avatar, "eyeLookOutLeft"), 0.5f, 1e-3f);
  EXPECT_FLOAT_EQ(WeightOf(*avatar, "eyeLookInLeft"), 0.0f);
  EXPECT_NEAR(WeightOf(*avatar, "eyeLookInRight"), 0.5f, 1e-3f);
  EXPECT_NEAR(WeightOf(*avatar, "eyeLookUpLeft"), 1.0f, 1e-3f);
  EXPECT_NEAR(WeightOf(*avatar, "eyeLookDownRight"), 1.0f, 1e-3f);
}

TEST(GltfAvatar, Vrm1PresetsStandInForMissingArkitTargets) {
  GlbBuilder b = gltf::testing::HumanoidQuad();
  b.json["extensionsUsed"] = {"VRMC_vrm"};
  b.json["extensions"]["VRMC_vrm"] = {
      {"specVersion", "1.0"},
      {"humanoid", {{"humanBones", {{"hips", {{"node", 1}}}, {"head", {{"node", 2}}}}}}},
      {"expressions",
       {{"preset",
         {{"aa", {{"morphTargetBinds", {{{"node", 0}, {"index", 0}, {"weight", 1.0}}}}}},
          {"ou", {{"morphTargetBinds", {{{"node", 0}, {"index", 1}, {"weight", 1.0}}}}}},
          {"blink", {{"morphTargetBinds", {{{"node", 0}, {"index", 2}, {"weight", 1.0}}}}}}}}}}};
  auto avatar = LoadGlb(b, "avatar.vrm");
  avatar->Pose(With({{Blendshape::kJawOpen, 0.8},
                     {Blendshape::kMouthPucker, 0.5},
                     {Blendshape::kEyeBlinkLeft, 1.0},
                     {Blendshape::kEyeBlinkRight, 1.0}}));
  ASSERT_EQ(avatar->weights().size(), 3u);
  EXPECT_FLOAT_EQ(avatar->weights()[0], 0.8f);  // aa
  EXPECT_FLOAT_EQ(avatar->weights()[1], 0.5f);  // ou
  EXPECT_FLOAT_EQ(avatar->weights()[2], 1.0f);  // blink: half from each eye
  EXPECT_NE(avatar->missing_warning().find("avatar.vrm: no targets for"), std::string::npos);
  EXPECT_EQ(avatar->missing_warning().find("jawOpen"), std::string::npos);
  EXPECT_EQ(avatar->missing_warning().find("eyeBlinkLeft"), std::string::npos);
  EXPECT_NE(avatar->missing_warning().find("mouthClose"), std::string::npos);
  // The head bone is the pivot.
  EXPECT_NEAR(avatar->neck_pivot().y, 1.5f, 1e-6f);
}

TEST(GltfAvatar, Vrm0BlinkLeftAndHeadMotionAboutThePivot) {
  GlbBuilder b = gltf::testing::HumanoidQuad();
  b.json["extensionsUsed"] = {"VRM"};
  b.json["extensions"]["VRM"] = {
      {"humanoid",
       {{"humanBones", {{{"bone", "hips"}, {"node", 1}}, {{"bone", "head"}, {"node", 2}}}}}},
      {"blendShapeMaster",
       {{"blendShapeGroups",
         {{{"name", "Blink_L"},
           {"presetName", "blink_l"},
           {"binds", {{{"mesh", 0}, {"index", 1}, {"weight", 100}}}}}}}}}};
  auto avatar = LoadGlb(b, "avatar0.vrm");
  avatar->Pose(With({{Blendshape::kEyeBlinkLeft, 0.6}}));
  EXPECT_FLOAT_EQ(avatar->weights()[1], 0.6f);

  // The pivot stays put under rotation; translation is in mm, the asset in metres; the rotation
  // is the built-in head's.
  HeadMotion motion;
  motion.ry = 0.3;
  motion.rx = -0.2;
  motion.tx = 10.0;
  motion.ty = 20.0;
  const render::Mat4 m = avatar->HeadModelMatrix(motion);
  const gltf::Vec3 c = avatar->neck_pivot();
  const float moved[3] = {m[0] * c.x + m[4] * c.y + m[8] * c.z + m[12],
                          m[1] * c.x + m[5] * c.y + m[9] * c.z + m[13],
                          m[2] * c.x + m[6] * c.y + m[10] * c.z + m[14]};
  EXPECT_NEAR(moved[0], c.x + 0.010f, 1e-6f);
  EXPECT_NEAR(moved[1], c.y - 0.020f, 1e-6f);  // OpenFace's y is down
  EXPECT_NEAR(moved[2], c.z, 1e-6f);
  const render::Mat4 builtin = avatar::HeadModelMatrix(motion);
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) {
      const auto i = static_cast<std::size_t>(col * 4 + row);
      EXPECT_NEAR(m[i], builtin[i], 1e-6f);
    }
}

TEST(GltfAvatar, PartsCarryMaterialBlendMaskAndCulling) {
  GlbBuilder b = gltf::testing::Quad();
  b.json["materials"] = {{{"name", "film"},
                          {"pbrMetallicRoughness",
                           {{"baseColorFactor", {0.5, 0.25, 1.0, 0.4}},
                            {"roughnessFactor", 0.2},
                            {"metallicFactor", 0.0}}},
                          {"alphaMode", "BLEND"},
                          {"doubleSided", true}}};
  b.json["meshes"][0]["primitives"][0]["material"] = 0;
  auto avatar = LoadGlb(b, "film.glb");
  ASSERT_EQ(avatar->parts().size(), 1u);
  const GltfPart& part = avatar->parts()[0];
  EXPECT_EQ(part.blend, render::BlendMode::kOverlay);
  EXPECT_FALSE(part.cull_back_faces);
  EXPECT_FLOAT_EQ(part.material.base_color[0], 0.5f);
  EXPECT_FLOAT_EQ(part.material.base_color[3], 0.4f);
  EXPECT_GT(part.material.shininess, 50.0f);

  b.json["materials"][0]["alphaMode"] = "MASK";
  b.json["materials"][0]["alphaCutoff"] = 0.3;
  b.json["materials"][0]["doubleSided"] = false;
  auto masked = LoadGlb(b, "mask.glb");
  EXPECT_EQ(masked->parts()[0].blend, render::BlendMode::kAuto);
  EXPECT_FLOAT_EQ(masked->parts()[0].alpha_cutoff, 0.3f);
  EXPECT_TRUE(masked->parts()[0].cull_back_faces);
}

// A head as boxes: a closed skin [-1, 1]^3 with a square hole in its front (z = 1), a socket (an
// open box from the hole back to z = 0, its rim on the hole's), a cube inside the socket, a bar
// from inside the socket to in front of the hole, a cube inside the head's solid beside the
// socket and a cube in front of the face. Each is its own primitive and material.
struct BoxHead {
  GlbBuilder b;
  int primitives = 0;

  void Add(const std::vector<float>& positions, const std::vector<std::uint16_t>& indices,
           const char* name) {
    const int position = b.AddFloats(positions, "VEC3");
    const int index = b.AddIndices(indices);
    b.json["materials"].push_back({{"name", name}});
    b.json["meshes"][0]["primitives"].push_back(
        {{"attributes", {{"POSITION", position}}}, {"indices", index}, {"material", primitives}});
    ++primitives;
  }
  // An axis-aligned box's 12 triangles, outward counter-clockwise.
  void AddCube(float cx, float cy, float cz, float hx, float hy, float hz, const char* name) {
    std::vector<float> p;
    for (int i = 0; i < 8; ++i) {
      p.push_back(cx + ((i & 1) ? hx : -hx));
      p.push_back(cy + ((i & 2) ? hy : -hy));
      p.push_back(cz + ((i & 4) ? hz : -hz));
    }
    Add(p, {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
            2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5},
        name);
  }

  BoxHead() {
    b.json["meshes"] = {{{"name", "head"}, {"primitives", nlohmann::json::array()}}};
    b.json["materials"] = nlohmann::json::array();
    b.json["nodes"] = {{{"name", "head"}, {"mesh", 0}}};
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    // The skin: corners 0-7 of [-1, 1]^3, the hole's corners 8-11 at z = 1; every face but the
    // front as two triangles, the front as four trapezoids around the hole.
    std::vector<float> skin;
    for (int i = 0; i < 8; ++i) {
      for (float c : {(i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f}) {
        skin.push_back(c);
      }
    }
    for (float c : {-0.5f, -0.5f, 1.0f, 0.5f, -0.5f, 1.0f, 0.5f, 0.5f, 1.0f, -0.5f, 0.5f, 1.0f}) {
      skin.push_back(c);
    }
    std::vector<std::uint16_t> skin_indices = {0, 2, 3, 0, 3, 1, 0, 1, 5, 0, 5, 4, 2, 6, 7,
                                               2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
    // Front (z = 1): outer 4 5 7 6, inner 8 9 10 11.
    for (std::uint16_t i :
         {4, 5, 9, 4, 9, 8, 5, 7, 10, 5, 10, 9, 7, 6, 11, 7, 11, 10, 6, 4, 8, 6, 8, 11}) {
      skin_indices.push_back(i);
    }
    Add(skin, skin_indices, "skin");
    // The socket: its rim 0-3 on the hole, its bottom 4-7 at z = 0.
    Add({-0.5f, -0.5f, 1, 0.5f, -0.5f, 1, 0.5f, 0.5f, 1, -0.5f, 0.5f, 1,
         -0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0},
        {0, 4, 5, 0, 5, 1, 1, 5, 6, 1, 6, 2, 2, 6, 7, 2, 7, 3, 3, 7, 4, 3, 4, 0, 4, 7, 6, 4, 6, 5},
        "socket");
    AddCube(0, 0, 0.5f, 0.1f, 0.1f, 0.1f, "inside");
    AddCube(0.2f, 0, 1.0f, 0.05f, 0.05f, 0.3f, "bar");  // z 0.7 .. 1.3
    AddCube(0.8f, 0.8f, 0, 0.1f, 0.1f, 0.1f, "buried");
    AddCube(0, 0, 2, 0.1f, 0.1f, 0.1f, "outside");
  }
};

TEST(GltfAvatar, PartsInASocketAreSeenOnlyWithinItsOpening) {
  auto avatar = LoadGlb(BoxHead().b, "boxes.glb");
  ASSERT_EQ(avatar->parts().size(), 6u);
  const std::vector<GltfPart>& parts = avatar->parts();
  EXPECT_TRUE(parts[0].skin);
  EXPECT_FALSE(parts[1].skin);
  ASSERT_EQ(avatar->openings().size(), 1u);
  EXPECT_EQ(parts[0].opening, -1);  // the skin
  EXPECT_EQ(parts[1].opening, 0);   // the socket
  EXPECT_EQ(parts[2].opening, 0);   // inside it
  EXPECT_EQ(parts[3].opening, 0);   // reaching out of it
  EXPECT_EQ(parts[4].opening, -1);  // in the solid, in no cavity
  EXPECT_EQ(parts[5].opening, -1);  // in the open
  // The outline: the rim's four corners, then the bar's eight (each of its triangles but the back
  // face's touches a corner in the open, at z = 1.3).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> outline;
  for (const GltfOpening::PartVertex& pv : avatar->openings()[0].outline) {
    outline.emplace_back(pv.part, pv.vertex);
  }
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> rim = {{1, 0}, {1, 1}, {1, 2}, {1, 3}};
  ASSERT_EQ(outline.size(), 12u);
  EXPECT_EQ(std::vector(outline.begin(), outline.begin() + 4), rim);
  for (std::size_t k = 4; k < outline.size(); ++k) {
    EXPECT_EQ(outline[k], std::pair(3u, static_cast<std::uint32_t>(k - 4)));
  }
}
// A mouth floor (a quad, z 10..80 mm) and a tongue (a dome 30 x 50 mm, 12 mm high, z 0..50 mm,
// its whole border its rim) in one primitive named for the tongue, both carried 10 mm down by
// jawOpen; a palate (a quad at y = 0) above. Metres, as glTF.
GlbBuilder MouthWithTongue() {
  GlbBuilder b;
  constexpr int kN = 11;  // dome grid, kN x kN vertices
  std::vector<float> p = {-0.03f, -0.02f, 0.01f, 0.03f,  -0.02f, 0.01f,
                          0.03f,  -0.02f, 0.08f, -0.03f, -0.02f, 0.08f};
  std::vector<std::uint16_t> idx = {0, 2, 1, 0, 3, 2};
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const float u = static_cast<float>(i) / (kN - 1), v = static_cast<float>(j) / (kN - 1);
      p.insert(p.end(), {-0.015f + 0.03f * u,
                         -0.02f + 0.012f * std::sin(3.14159265f * u) * std::sin(3.14159265f * v),
                         0.05f * v});
    }
  for (int j = 0; j + 1 < kN; ++j)
    for (int i = 0; i + 1 < kN; ++i) {
      const auto a = static_cast<std::uint16_t>(4 + j * kN + i);
      const auto c = static_cast<std::uint16_t>(a + kN);
      idx.insert(idx.end(),
                 {a, c, static_cast<std::uint16_t>(a + 1), static_cast<std::uint16_t>(a + 1), c,
                  static_cast<std::uint16_t>(c + 1)});
    }
  std::vector<float> down;
  for (std::size_t k = 0; k < p.size() / 3; ++k) down.insert(down.end(), {0, -0.01f, 0});
  const int positions = b.AddFloats(p, "VEC3");
  const int indices = b.AddIndices(idx);
  const int jaw = b.AddFloats(down, "VEC3");
  const int palate_positions =
      b.AddFloats({-0.04f, 0, -0.01f, 0.04f, 0, -0.01f, 0.04f, 0, 0.09f, -0.04f, 0, 0.09f}, "VEC3");
  const int palate_indices = b.AddIndices({0, 1, 2, 0, 2, 3});
  b.json["meshes"] = {
      {{"name", "gums and tongue"},
       {"primitives",
        {{{"attributes", {{"POSITION", positions}}},
          {"indices", indices},
          {"targets", {{{"POSITION", jaw}}}}}}},
       {"extras", {{"targetNames", {"jawOpen"}}}}},
      {{"name", "palate"},
       {"primitives",
        {{{"attributes", {{"POSITION", palate_positions}}}, {"indices", palate_indices}}}}}};
  b.json["nodes"] = {{{"name", "mouth"}, {"mesh", 0}}, {{"name", "palate"}, {"mesh", 1}}};
  b.json["scenes"] = {{{"nodes", {0, 1}}}};
  b.json["scene"] = 0;
  return b;
}

TEST(GltfAvatar, TheTongueIslandIsRiggedWithBadinsParametersAndKeptBelowThePalate) {
  auto avatar = LoadGlb(MouthWithTongue(), "mouth.glb");
  ASSERT_TRUE(avatar->tongue().has_value());
  const GltfTongue& tongue = *avatar->tongue();
  EXPECT_EQ(tongue.part, 0u);
  EXPECT_EQ(tongue.vertices.size(), 121u);  // the dome, not the floor
  EXPECT_EQ(tongue.vertices.front(), 4u);
  EXPECT_EQ(tongue.rim.size(), 40u);  // its border
  const render::Mesh& mesh = avatar->parts()[0].mesh;
  const std::uint32_t centre = 4 + 5 * 11 + 5;  // s = 0.5, 15 mm from the rim
  const auto at = [&](std::uint32_t v) {
    return std::array<float, 3>{mesh.vertices[v].position[0], mesh.vertices[v].position[1],
                                mesh.vertices[v].position[2]};
  };
  avatar->Pose({});
  const auto rest = at(centre);
  EXPECT_NEAR(rest[1], -0.008f, 1e-6f);
  FaceState s;
  s.tongue.td = 1;  // dorsum up 3 mm at the middle
  avatar->Pose(s);
  EXPECT_NEAR(at(centre)[1] - rest[1], 0.003f, 2e-4f);
  s = {};
  s.tongue.tb = 1;  // body forward 3.5 mm at the middle
  avatar->Pose(s);
  EXPECT_NEAR(at(centre)[2] - rest[2], 0.0035f, 2e-4f);
  EXPECT_NEAR(at(centre)[1], rest[1], 1e-6f);
  // TD = +3 would lift the dorsum 9 mm, to 1 mm above the palate: it stops below it, and the
  // rim stays where the floor holds it.
  s = {};
  s.tongue.td = 3;
  s.tongue.ttv = 3;
  avatar->Pose(s);
  float top = -1;
  for (std::uint32_t v : tongue.vertices) top = std::max(top, mesh.vertices[v].position[1]);
  EXPECT_LT(top, 0.0f);
  EXPECT_GT(at(centre)[1] - rest[1], 0.005f);
  for (std::uint32_t v : tongue.rim) EXPECT_FLOAT_EQ(mesh.vertices[v].position[1], -0.02f);
  // The jaw carries it; with JH = -3 it follows 0.8 of the jaw's 10 mm, the floor all of it.
  s = With({{Blendshape::kJawOpen, 1.0}});
  s.tongue.jh = -3;
  avatar->Pose(s);
  EXPECT_NEAR(at(centre)[1] - rest[1], -0.008f, 2e-4f);
  EXPECT_NEAR(mesh.vertices[0].position[1], -0.03f, 1e-6f);
  // Out of range and not finite parameters are limited, not passed on.
  s = {};
  s.tongue.tb = 1e9;
  s.tongue.td = std::nan("");
  avatar->Pose(s);
  EXPECT_NEAR(at(centre)[2] - rest[2], 3 * 0.0035f, 5e-4f);
  EXPECT_NEAR(at(centre)[1], rest[1], 1e-6f);
}

// Every vertex (position, normal, colour) of two avatars' parts, equal.
void ExpectSameParts(const GltfAvatar& a, const GltfAvatar& b) {
  ASSERT_EQ(a.parts().size(), b.parts().size());
  for (std::size_t p = 0; p < a.parts().size(); ++p) {
    const std::vector<render::Vertex>& va = a.parts()[p].mesh.vertices;
    const std::vector<render::Vertex>& vb = b.parts()[p].mesh.vertices;
    ASSERT_EQ(va.size(), vb.size());
    for (std::size_t v = 0; v < va.size(); ++v) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(va[v].position[k], vb[v].position[k]) << "part " << p << " vertex " << v;
        ASSERT_EQ(va[v].normal[k], vb[v].normal[k]) << "part " << p << " vertex " << v;
      }
      for (int k = 0; k < 4; ++k) ASSERT_EQ(va[v].color[k], vb[v].color[k]);
    }
    EXPECT_EQ(a.parts()[p].opening, b.parts()[p].opening);
  }
}

TEST(GltfAvatar, ACloneOfAPosedAvatarStartsAtRestAndPosesAsAFreshLoad) {
  for (GlbBuilder glb : {MouthWithTongue(), BoxHead().b}) {
    auto original = LoadGlb(glb, "avatar.glb");
    auto fresh = LoadGlb(glb, "avatar.glb");
    FaceState s = With({{Blendshape::kJawOpen, 0.7}});
    s.tongue.td = 2;
    s.tongue.tb = -1;
    original->Pose(s);  // the clone must not keep this pose
    const std::unique_ptr<GltfAvatar> clone = original->Clone();
    EXPECT_EQ(&clone->asset(), &original->asset());  // shared, not copied
    EXPECT_EQ(clone->openings().size(), fresh->openings().size());
    EXPECT_EQ(clone->tongue().has_value(), fresh->tongue().has_value());
    ExpectSameParts(*clone, *fresh);
    clone->Pose(s);
    fresh->Pose(s);
    ExpectSameParts(*clone, *fresh);
    EXPECT_EQ(clone->weights(), fresh->weights());
    // The original goes on as before.
    original->Pose({});
    fresh->Pose({});
    ExpectSameParts(*original, *fresh);
  }
}

}  // namespace
}  // namespace avp::avatar
