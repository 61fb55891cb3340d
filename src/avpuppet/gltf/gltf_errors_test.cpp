// Every kind of bad file LoadAvatarAsset refuses: each gives a one-line std::runtime_error that
// names the file and the problem (and, under the sanitizers, reads nothing out of range).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/gltf/gltf_loader.h"
#include "avpuppet/gltf/testing/glb_builder.h"

namespace avp::gltf {
namespace {

using avp::testing::ErrorOf;
using testing::GlbBuilder;
using testing::Quad;
using testing::QuadWithTargets;

class GltfErrors : public ::testing::Test {
 protected:
  // The error of loading `bytes` as `name`; checks it is one line naming the file.
  std::string ErrorOfBytes(const std::vector<std::uint8_t>& bytes,
                           const std::string& name = "bad.glb", LoadOptions options = {}) {
    GlbBuilder::WriteBytes(dir_ / name, bytes);
    return ErrorOfPath(dir_ / name, options);
  }
  std::string ErrorOfGlb(GlbBuilder b, LoadOptions options = {}) {
    return ErrorOfBytes(b.Glb(), "bad.glb", options);
  }
  static std::string ErrorOfPath(const std::filesystem::path& path, LoadOptions options = {}) {
    const std::string error = ErrorOf([&] { LoadAvatarAsset(path, options); });
    EXPECT_NE(error, "") << "no error for " << path;
    EXPECT_EQ(error.rfind(path.string() + ": ", 0), 0u) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    return error;
  }
  avp::testing::TempDir dir_;
};

#define EXPECT_HAS(error, part) EXPECT_NE((error).find(part), std::string::npos) << (error)

TEST_F(GltfErrors, MissingFile) { EXPECT_HAS(ErrorOfPath(dir_ / "absent.glb"), "cannot open"); }

TEST_F(GltfErrors, NotGltf) {
  const std::string text = "P3 this is not a model\n";
  EXPECT_HAS(ErrorOfBytes({text.begin(), text.end()}, "model.glb"), "not a glTF file");
  const std::string json = "{\"hello\": 1}";
  EXPECT_HAS(ErrorOfBytes({json.begin(), json.end()}, "model.gltf"), "not a valid glTF file");
  const std::string broken = "{\"asset\": {\"version\": \"2.0\"";
  EXPECT_HAS(ErrorOfBytes({broken.begin(), broken.end()}, "model.gltf"), "not a valid glTF file");
  EXPECT_HAS(ErrorOfBytes({}, "empty.glb"), "not a glTF file");
}

TEST_F(GltfErrors, TruncatedGlb) {
  std::vector<std::uint8_t> glb = QuadWithTargets().Glb();
  for (std::size_t keep : {std::size_t{8}, std::size_t{30}, glb.size() - 9, glb.size() - 1}) {
    const std::vector<std::uint8_t> cut(glb.begin(), glb.begin() + static_cast<long>(keep));
    EXPECT_HAS(ErrorOfBytes(cut), "truncated GLB");
  }
  // The header's length is right but the BIN chunk claims more than is there.
  std::vector<std::uint8_t> lying = glb;
  const std::size_t json_length = lying[12] | lying[13] << 8;
  lying[20 + json_length] += 8;
  EXPECT_HAS(ErrorOfBytes(lying), "truncated GLB");
}

TEST_F(GltfErrors, MissingOrShortBuffers) {
  GlbBuilder b = Quad();
  b.WriteGltf(dir_ / "model.gltf", "model.bin");
  std::filesystem::remove(dir_ / "model.bin");
  EXPECT_HAS(ErrorOfPath(dir_ / "model.gltf"), "model.bin");

  GlbBuilder short_buffer = Quad();
  short_buffer.json["buffers"][0]["byteLength"] = short_buffer.bin.size() + 64;
  EXPECT_HAS(ErrorOfGlb(short_buffer), "not a valid glTF file");

  GlbBuilder no_bin = Quad();
  no_bin.json["buffers"][0]["byteLength"] = no_bin.bin.size();
  no_bin.bin.clear();
  EXPECT_HAS(ErrorOfGlb(no_bin), "not a valid glTF file");

  GlbBuilder view_past = Quad();
  view_past.json["bufferViews"][0]["byteLength"] = 4096;
  EXPECT_HAS(ErrorOfGlb(view_past), "bufferView 0 (bytes 0..4096) runs past the end of buffer 0");
}

TEST_F(GltfErrors, AccessorsOutOfRange) {
  GlbBuilder count = Quad();
  count.json["accessors"][0]["count"] = 5;
  EXPECT_HAS(ErrorOfGlb(count), "POSITION (accessor 0) runs past the end of its bufferView");

  GlbBuilder offset = Quad();
  offset.json["accessors"][0]["byteOffset"] = 4;
  EXPECT_HAS(ErrorOfGlb(offset), "runs past the end of its bufferView");

  GlbBuilder huge = Quad();
  huge.json["accessors"][0]["count"] = 4000000000u;
  EXPECT_HAS(ErrorOfGlb(huge), "implausible count");

  GlbBuilder missing = Quad();
  missing.json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 42;
  EXPECT_HAS(ErrorOfGlb(missing), "NORMAL refers to accessor 42, which does not exist");

  GlbBuilder view = Quad();
  view.json["accessors"][1]["bufferView"] = 9;
  EXPECT_HAS(ErrorOfGlb(view), "invalid bufferView");

  GlbBuilder indices = Quad();
  indices.json["accessors"][1]["count"] = 12;
  EXPECT_HAS(ErrorOfGlb(indices), "indices (accessor 1) runs past the end");

  GlbBuilder values = QuadWithTargets();  // accessor 4 is "zeros": sparse values past the view
  values.json["accessors"][4]["sparse"]["values"]["byteOffset"] = 8;
  EXPECT_HAS(ErrorOfGlb(values), "sparse values runs past the end of their bufferView");

  GlbBuilder sparse_count = QuadWithTargets();
  sparse_count.json["accessors"][4]["sparse"]["count"] = 3;
  EXPECT_HAS(ErrorOfGlb(sparse_count), "sparse indices runs past the end");
}

TEST_F(GltfErrors, WrongAccessorTypes) {
  GlbBuilder vec2 = Quad();
  vec2.json["accessors"][0]["type"] = "VEC2";
  vec2.json["accessors"][0]["count"] = 6;
  EXPECT_HAS(ErrorOfGlb(vec2), "POSITION (accessor 0) is VEC2 of FLOAT, expected VEC3 of FLOAT");

  GlbBuilder indices = Quad();
  indices.json["accessors"][1]["componentType"] = testing::kFloat;
  indices.json["accessors"][1]["count"] = 3;
  EXPECT_HAS(ErrorOfGlb(indices), "indices (accessor 1) is SCALAR of FLOAT");

  GlbBuilder colour = Quad();
  const std::vector<std::uint8_t> rgb(12, 255);
  const int view = colour.AddView(rgb.data(), rgb.size());
  colour.json["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] =
      colour.AddAccessor({{"bufferView", view},
                          {"componentType", testing::kUnsignedByte},
                          {"count", 4},
                          {"type", "VEC3"}});
  EXPECT_HAS(ErrorOfGlb(colour),
             "COLOR_0 (accessor 2) has integer components that are not normalized");

  GlbBuilder counts = Quad();
  counts.json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] =
      counts.AddFloats({0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3");
  EXPECT_HAS(ErrorOfGlb(counts), "NORMAL has 3 elements for 4 vertices");
}

TEST_F(GltfErrors, IndexOutOfRangeOfTheVertices) {
  GlbBuilder b;
  const int positions = b.AddFloats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int indices = b.AddIndices({0, 1, 7});
  b.json["meshes"] = {
      {{"primitives", {{{"attributes", {{"POSITION", positions}}}, {"indices", indices}}}}}};
  b.json["nodes"] = {{{"mesh", 0}}};
  b.json["scenes"] = {{{"nodes", {0}}}};
  EXPECT_HAS(ErrorOfGlb(b), "mesh 0 primitive 0 index 7 is out of range of its 3 vertices");
}

TEST_F(GltfErrors, SparseIndexOutOfRange) {
  GlbBuilder b = Quad();
  b.json["meshes"][0]["primitives"][0]["targets"] = {
      {{"POSITION", b.AddSparseVec3(4, {9}, {1, 0, 0})}}};
  EXPECT_HAS(ErrorOfGlb(b), "sparse index 9 is out of range of its 4 elements");
}

TEST_F(GltfErrors, NoTriangleMesh) {
  GlbBuilder points = Quad();
  points.json["meshes"][0]["primitives"][0]["mode"] = 0;
  EXPECT_HAS(ErrorOfGlb(points), "no triangle mesh");
  GlbBuilder empty = Quad();
  empty.json["nodes"][0].erase("mesh");
  EXPECT_HAS(ErrorOfGlb(empty), "no triangle mesh");
}

TEST_F(GltfErrors, NoUsableMorphTargetsWhenRequired) {
  const LoadOptions required{.require_targets = true};
  EXPECT_HAS(ErrorOfGlb(Quad(), required), "no usable morph targets (0 targets");
  GlbBuilder zeros = Quad();
  zeros.json["meshes"][0]["primitives"][0]["targets"] = {
      {{"POSITION", zeros.AddSparseVec3(4, {0}, {0, 0, 0})}}};
  EXPECT_HAS(ErrorOfGlb(zeros, required), "no usable morph targets (1 targets, none moves");
  // Not required: loads.
  GlbBuilder fine = zeros;
  avp::testing::TempDir dir;
  fine.WriteGlb(dir / "ok.glb");
  EXPECT_EQ(LoadAvatarAsset(dir / "ok.glb").targets.size(), 1u);
}

TEST_F(GltfErrors, TargetCountsDifferBetweenPrimitives) {
  GlbBuilder b = QuadWithTargets();
  auto second = b.json["meshes"][0]["primitives"][0];
  second["targets"].erase(0);
  b.json["meshes"][0]["primitives"].push_back(second);
  EXPECT_HAS(ErrorOfGlb(b), "mesh 0 primitive 1 has 2 morph targets, its primitive 0 has 3");
}

TEST_F(GltfErrors, VrmBindingsToMissingMeshesAndTargets) {
  const auto vrm0 = [](int mesh, int index) {
    GlbBuilder b = QuadWithTargets();
    b.json["extensions"]["VRM"]["blendShapeMaster"]["blendShapeGroups"] = {
        {{"name", "A"},
         {"presetName", "a"},
         {"binds", {{{"mesh", mesh}, {"index", index}, {"weight", 100}}}}}};
    return b;
  };
  EXPECT_HAS(ErrorOfGlb(vrm0(3, 0)), "VRM expression 'aa' binds mesh 3, which does not exist");
  EXPECT_HAS(ErrorOfGlb(vrm0(0, 7)), "binds morph target 7 of mesh 0, which has 3");

  GlbBuilder vrm1 = QuadWithTargets();
  vrm1.json["nodes"].push_back({{"name", "empty"}});
  vrm1.json["extensions"]["VRMC_vrm"]["expressions"]["preset"]["blink"]["morphTargetBinds"] = {
      {{"node", 1}, {"index", 0}, {"weight", 1}}};
  EXPECT_HAS(ErrorOfGlb(vrm1), "VRM expression 'blink' binds node 1, which has no mesh");
  vrm1.json["extensions"]["VRMC_vrm"]["expressions"]["preset"]["blink"]["morphTargetBinds"] = {
      {{"node", 5}, {"index", 0}}};
  EXPECT_HAS(ErrorOfGlb(vrm1), "binds node 5, which does not exist");

  GlbBuilder head = QuadWithTargets();
  head.json["extensions"]["VRMC_vrm"]["humanoid"]["humanBones"]["head"]["node"] = 12;
  EXPECT_HAS(ErrorOfGlb(head), "VRM head bone is node 12, which does not exist");
}

TEST_F(GltfErrors, BadNodesMaterialsAndImages) {
  GlbBuilder cycle = Quad();
  cycle.json["nodes"][0]["children"] = {0};
  EXPECT_HAS(ErrorOfGlb(cycle), "the node hierarchy has a cycle");

  GlbBuilder mesh = Quad();
  mesh.json["nodes"][0]["mesh"] = 4;
  EXPECT_HAS(ErrorOfGlb(mesh), "node 0 refers to mesh 4, which does not exist");

  GlbBuilder material = Quad();
  material.json["meshes"][0]["primitives"][0]["material"] = 2;
  EXPECT_HAS(ErrorOfGlb(material), "refers to material 2, which does not exist");

  GlbBuilder image = Quad();
  const std::string junk = "this is not a PNG";
  const int view = image.AddView(junk.data(), junk.size());
  image.json["images"] = {{{"bufferView", view}, {"mimeType", "image/png"}}};
  image.json["textures"] = {{{"source", 0}}};
  image.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  EXPECT_HAS(ErrorOfGlb(image), "image 0 could not be decoded");

  GlbBuilder image_past = image;
  image_past.json["bufferViews"][static_cast<std::size_t>(view)]["byteLength"] = 1 << 20;
  EXPECT_HAS(ErrorOfGlb(image_past), "runs past the end of buffer 0");

  GlbBuilder external = image;
  external.json["images"] = {{{"uri", "absent.png"}}};
  external.WriteGltf(dir_ / "external.gltf", "external.bin");
  EXPECT_HAS(ErrorOfPath(dir_ / "external.gltf"), "image 0 ('absent.png') could not be read");

  GlbBuilder draco = Quad();
  draco.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  draco.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  EXPECT_HAS(ErrorOfGlb(draco), "requires the extension KHR_draco_mesh_compression");
}

TEST_F(GltfErrors, BadFaceExtras) {
  GlbBuilder vertex = Quad();
  vertex.json["meshes"][0]["extras"]["landmarks68"] = {
      {{"id", 0}, {"primitive", 0}, {"vertex", 4}}};
  EXPECT_HAS(ErrorOfGlb(vertex), "extras.landmarks68[0] vertex 4");
  GlbBuilder primitive = Quad();
  primitive.json["meshes"][0]["extras"]["landmarks68"] = {
      {{"id", 0}, {"primitive", 3}, {"vertex", 0}}};
  EXPECT_HAS(ErrorOfGlb(primitive), "refers to primitive 3");
  GlbBuilder eye = Quad();
  eye.json["meshes"][0]["extras"]["eyeballs"]["left"] = {{"centre", {0, 0}}};
  EXPECT_HAS(ErrorOfGlb(eye), "extras.eyeballs.left.centre is not an array of 3 numbers");
}

// Every integer of the document (accessors, bufferViews, sparse blocks, primitives, nodes, VRM
// bindings, landmarks) replaced, one at a time, by awkward values: each file either loads or is
// refused with a runtime_error (under the sanitizers: without reading out of range).
TEST_F(GltfErrors, AwkwardNumbersAnywhereLoadOrFailCleanly) {
  GlbBuilder base = QuadWithTargets();
  base.json["extensions"]["VRMC_vrm"]["expressions"]["preset"]["aa"]["morphTargetBinds"] = {
      {{"node", 0}, {"index", 1}, {"weight", 1}}};
  base.json["meshes"][0]["extras"]["landmarks68"] = {{{"id", 0}, {"primitive", 0}, {"vertex", 2}}};
  // Paths of every integer in the document.
  std::vector<nlohmann::json::json_pointer> numbers;
  const nlohmann::json flat = base.json.flatten();
  for (const auto& [path, value] : flat.items()) {
    if (value.is_number_integer() || value.is_number_unsigned()) numbers.emplace_back(path);
  }
  ASSERT_GT(numbers.size(), 40u);
  const std::vector<long long> awkward = {-1, 0, 1, 3, 5, 13, 4096, 2147483647LL, 4294967301LL};
  int loaded = 0, refused = 0;
  for (const auto& path : numbers) {
    for (long long value : awkward) {
      GlbBuilder b = base;
      b.json[path] = value;
      GlbBuilder::WriteBytes(dir_ / "awkward.glb", b.Glb());
      try {
        LoadAvatarAsset(dir_ / "awkward.glb");
        ++loaded;
      } catch (const std::runtime_error&) {
        ++refused;
      }
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(loaded, 0);
}

}  // namespace
}  // namespace avp::gltf
