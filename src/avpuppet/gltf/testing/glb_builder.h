// Test-only: writes small glTF files (GLB, or .gltf + .bin) from a JSON document and a binary
// buffer built in the test, so each test states exactly the bytes the loader sees.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace avp::gltf::testing {

constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kFloat = 5126;

class GlbBuilder {
 public:
  GlbBuilder() {
    json["asset"] = {{"version", "2.0"}, {"generator", "avpuppet glb_builder"}};
    json["buffers"] = nlohmann::json::array({nlohmann::json::object()});
    json["bufferViews"] = nlohmann::json::array();
    json["accessors"] = nlohmann::json::array();
  }

  // Appends bytes to the buffer (4-byte aligned) as a new bufferView; returns its index.
  int AddView(const void* data, std::size_t size) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    const std::size_t offset = bin.size();
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    bin.insert(bin.end(), bytes, bytes + size);
    json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
    return static_cast<int>(json["bufferViews"].size()) - 1;
  }

  int AddAccessor(nlohmann::json accessor) {
    json["accessors"].push_back(std::move(accessor));
    return static_cast<int>(json["accessors"].size()) - 1;
  }

  // A dense FLOAT accessor of `type` ("VEC3", ...) over new bytes.
  int AddFloats(const std::vector<float>& values, const char* type) {
    const int n = std::string(type) == "SCALAR" ? 1 : std::string(type).back() - '0';
    const int view = AddView(values.data(), values.size() * sizeof(float));
    return AddAccessor({{"bufferView", view},
                        {"componentType", kFloat},
                        {"count", values.size() / static_cast<std::size_t>(n)},
                        {"type", type}});
  }

  int AddIndices(const std::vector<std::uint16_t>& indices) {
    const int view = AddView(indices.data(), indices.size() * 2);
    return AddAccessor({{"bufferView", view},
                        {"componentType", kUnsignedShort},
                        {"count", indices.size()},
                        {"type", "SCALAR"}});
  }

  // A VEC3 FLOAT accessor of `count` elements: zeros (no bufferView) or `base`'s bytes, with the
  // sparse substitutions `at` -> `values`.
  int AddSparseVec3(std::size_t count, const std::vector<std::uint16_t>& at,
                    const std::vector<float>& values, const std::vector<float>* base = nullptr) {
    const int indices_view = AddView(at.data(), at.size() * 2);
    const int values_view = AddView(values.data(), values.size() * sizeof(float));
    nlohmann::json a = {
        {"componentType", kFloat},
        {"count", count},
        {"type", "VEC3"},
        {"sparse",
         {{"count", at.size()},
          {"indices", {{"bufferView", indices_view}, {"componentType", kUnsignedShort}}},
          {"values", {{"bufferView", values_view}}}}}};
    if (base != nullptr) a["bufferView"] = AddView(base->data(), base->size() * sizeof(float));
    return AddAccessor(std::move(a));
  }

  // The GLB bytes: header, JSON chunk (space padded), BIN chunk (zero padded) when non-empty.
  std::vector<std::uint8_t> Glb() {
    Finish();
    std::string text = json.dump();
    while (text.size() % 4 != 0) text += ' ';
    std::vector<std::uint8_t> padded = bin;
    while (padded.size() % 4 != 0) padded.push_back(0);
    std::vector<std::uint8_t> out;
    const auto put32 = [&](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    };
    const std::size_t total = 12 + 8 + text.size() + (padded.empty() ? 0 : 8 + padded.size());
    put32(0x46546C67u);
    put32(2);
    put32(static_cast<std::uint32_t>(total));
    put32(static_cast<std::uint32_t>(text.size()));
    put32(0x4E4F534Au);
    out.insert(out.end(), text.begin(), text.end());
    if (!padded.empty()) {
      put32(static_cast<std::uint32_t>(padded.size()));
      put32(0x004E4942u);
      out.insert(out.end(), padded.begin(), padded.end());
    }
    return out;
  }

  void WriteGlb(const std::filesystem::path& path) { WriteBytes(path, Glb()); }

  // `path` (.gltf) and `bin_name` beside it holding the buffer.
  void WriteGltf(const std::filesystem::path& path, const std::string& bin_name) {
    Finish();
    json["buffers"][0]["uri"] = bin_name;
    WriteBytes(path.parent_path() / bin_name, bin);
    std::ofstream(path) << json.dump(1);
  }

  static void WriteBytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& b) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }

  nlohmann::json json;
  std::vector<std::uint8_t> bin;

 private:
  void Finish() {
    if (!json["buffers"][0].contains("byteLength")) json["buffers"][0]["byteLength"] = bin.size();
  }
};

// A unit quad in the z = 0 plane (4 vertices, 2 triangles, counter-clockwise seen from +z) as
// mesh 0 of node 0 in scene 0; no normals (the loader computes them), no material.
inline GlbBuilder Quad() {
  GlbBuilder b;
  const int positions = b.AddFloats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3");
  const int indices = b.AddIndices({0, 1, 2, 0, 2, 3});
  b.json["meshes"] = {
      {{"name", "quad"},
       {"primitives", {{{"attributes", {{"POSITION", positions}}}, {"indices", indices}}}}}};
  b.json["nodes"] = {{{"name", "quad"}, {"mesh", 0}}};
  b.json["scenes"] = {{{"nodes", {0}}}};
  b.json["scene"] = 0;
  return b;
}

// The quad with three morph targets: "dense" (a dense accessor moving vertex 2 up in z by 1),
// "sparse" (a sparse accessor over a dense bufferView: the base moves vertex 0 by (0, 0, 0.5),
// the sparse part replaces vertex 1's delta with (0, 0, 2)) and "zeros" (sparse without a
// bufferView: only vertex 3, by (0.25, 0, 0)), named in mesh.extras.targetNames, with
// mesh.weights (0, 0.5, 0).
inline GlbBuilder QuadWithTargets() {
  GlbBuilder b = Quad();
  const int dense = b.AddFloats({0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0}, "VEC3");
  const std::vector<float> base = {0, 0, 0.5f, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const int sparse = b.AddSparseVec3(4, {1}, {0, 0, 2}, &base);
  const int zeros = b.AddSparseVec3(4, {3}, {0.25f, 0, 0});
  auto& mesh = b.json["meshes"][0];
  mesh["primitives"][0]["targets"] = {
      {{"POSITION", dense}}, {{"POSITION", sparse}}, {{"POSITION", zeros}}};
  mesh["extras"] = {{"targetNames", {"dense", "sparse", "zeros"}}};
  mesh["weights"] = {0, 0.5, 0};
  return b;
}

// The quad as a humanoid for VRM files: node 0 the face, hips at y = 1 (node 1), its child the
// head bone at y = 1.5 (node 2); no target names or weights, so VRM bindings name the targets.
inline GlbBuilder HumanoidQuad() {
  GlbBuilder b = QuadWithTargets();
  auto& mesh = b.json["meshes"][0];
  mesh.erase("extras");
  mesh.erase("weights");
  b.json["nodes"] = {{{"name", "face"}, {"mesh", 0}},
                     {{"name", "hips"}, {"translation", {0, 1, 0}}, {"children", {2}}},
                     {{"name", "head"}, {"translation", {0, 0.5, 0}}}};
  b.json["scenes"] = {{{"nodes", {0, 1}}}};
  return b;
}

}  // namespace avp::gltf::testing
