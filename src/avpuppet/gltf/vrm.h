// The VRM extensions of a glTF model (VRM 0.x "VRM", VRM 1.0 "VRMC_vrm"): expressions with
// their morph-target bindings, preset names normalised to VRM 1.0's, and the head bone. The
// references are returned as written; the loader checks them against the model's meshes.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace tinygltf {
class Model;
}

namespace avp::gltf {

struct VrmBind {
  int mesh = -1;        // VRM 0.x: glTF mesh index
  int node = -1;        // VRM 1.0: glTF node index (whose mesh is bound)
  int index = -1;       // morph target of that mesh
  float weight = 1.0f;  // 0..1
};

struct VrmExpression {
  std::string name;
  bool preset = false;
  bool is_binary = false;
  std::vector<VrmBind> binds;
};

struct VrmResult {
  std::string version;  // "0.x", "1.0" or empty (not a VRM)
  std::vector<VrmExpression> expressions;
  int head_node = -1;
};

// VRM 0.x's preset name (a, i, u, e, o, blink, blink_l, blink_r, joy, angry, sorrow, fun,
// lookup, lookdown, lookleft, lookright, neutral) as VRM 1.0 names it; "" when it is not one
// (e.g. "unknown").
std::string Vrm1PresetName(std::string_view vrm0_preset);

// Reads the model's VRM extension; `fail` is called (and must throw) on a malformed one.
VrmResult ReadVrm(const tinygltf::Model& model,
                  const std::function<void(const std::string&)>& fail);

}  // namespace avp::gltf
