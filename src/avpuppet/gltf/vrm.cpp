#include "avpuppet/gltf/vrm.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace avp::gltf {
namespace {

const tinygltf::Value& Member(const tinygltf::Value& object, const char* key) {
  static const tinygltf::Value kNull;
  return object.IsObject() && object.Has(key) ? object.Get(key) : kNull;
}

std::string String(const tinygltf::Value& object, const char* key) {
  const tinygltf::Value& v = Member(object, key);
  return v.IsString() ? v.Get<std::string>() : std::string();
}

bool Bool(const tinygltf::Value& object, const char* key) {
  const tinygltf::Value& v = Member(object, key);
  return v.IsBool() && v.Get<bool>();
}

// An integer member, or `missing` when absent; `fail` when present but not an integer.
int Int(const tinygltf::Value& object, const char* key, const std::string& what,
        const std::function<void(const std::string&)>& fail, int missing = -1) {
  const tinygltf::Value& v = Member(object, key);
  if (!v.IsObject() && !v.IsArray() && !v.IsNumber() && !v.IsString() && !v.IsBool()) {
    return missing;
  }
  if (!v.IsNumber() || v.GetNumberAsDouble() != std::floor(v.GetNumberAsDouble()) ||
      std::fabs(v.GetNumberAsDouble()) > 1e9) {
    fail(what + "." + key + " is not an integer");
  }
  return v.GetNumberAsInt();
}

float Number(const tinygltf::Value& object, const char* key, float missing) {
  const tinygltf::Value& v = Member(object, key);
  return v.IsNumber() ? static_cast<float>(v.GetNumberAsDouble()) : missing;
}

constexpr std::array<const char*, 18> kVrm1Presets = {
    "aa",        "ih",         "ou",       "ee",       "oh",        "blink",
    "blinkLeft", "blinkRight", "happy",    "angry",    "sad",       "relaxed",
    "surprised", "lookUp",     "lookDown", "lookLeft", "lookRight", "neutral"};

VrmResult ReadVrm0(const tinygltf::Value& vrm,
                   const std::function<void(const std::string&)>& fail) {
  VrmResult out;
  out.version = "0.x";
  const tinygltf::Value& groups = Member(Member(vrm, "blendShapeMaster"), "blendShapeGroups");
  for (std::size_t g = 0; groups.IsArray() && g < groups.ArrayLen(); ++g) {
    const tinygltf::Value& group = groups.Get(static_cast<int>(g));
    const std::string what = "VRM blendShapeGroups[" + std::to_string(g) + "]";
    VrmExpression e;
    const std::string preset = Vrm1PresetName(String(group, "presetName"));
    e.preset = !preset.empty();
    e.name = e.preset ? preset : String(group, "name");
    if (e.name.empty()) e.name = "expression_" + std::to_string(g);
    e.is_binary = Bool(group, "isBinary");
    const tinygltf::Value& binds = Member(group, "binds");
    for (std::size_t b = 0; binds.IsArray() && b < binds.ArrayLen(); ++b) {
      const tinygltf::Value& bind = binds.Get(static_cast<int>(b));
      const std::string bind_what = what + ".binds[" + std::to_string(b) + "]";
      VrmBind vb;
      vb.mesh = Int(bind, "mesh", bind_what, fail);
      vb.index = Int(bind, "index", bind_what, fail);
      if (vb.mesh < 0 || vb.index < 0) fail(bind_what + " lacks its mesh or index");
      vb.weight = std::clamp(Number(bind, "weight", 100.0f) / 100.0f, 0.0f, 1.0f);
      e.binds.push_back(vb);
    }
    out.expressions.push_back(std::move(e));
  }
  const tinygltf::Value& bones = Member(Member(vrm, "humanoid"), "humanBones");
  for (std::size_t b = 0; bones.IsArray() && b < bones.ArrayLen(); ++b) {
    const tinygltf::Value& bone = bones.Get(static_cast<int>(b));
    if (String(bone, "bone") == "head") {
      out.head_node = Int(bone, "node", "VRM humanoid.humanBones[" + std::to_string(b) + "]", fail);
    }
  }
  return out;
}

void ReadVrm1Expressions(const tinygltf::Value& group, bool preset, VrmResult* out,
                         const std::function<void(const std::string&)>& fail) {
  if (!group.IsObject()) return;
  for (const std::string& name : group.Keys()) {
    const tinygltf::Value& expression = group.Get(name);
    const std::string what =
        std::string("VRMC_vrm expressions.") + (preset ? "preset." : "custom.") + name;
    VrmExpression e;
    e.name = name;
    e.preset =
        preset && std::find(kVrm1Presets.begin(), kVrm1Presets.end(), name) != kVrm1Presets.end();
    e.is_binary = Bool(expression, "isBinary");
    const tinygltf::Value& binds = Member(expression, "morphTargetBinds");
    for (std::size_t b = 0; binds.IsArray() && b < binds.ArrayLen(); ++b) {
      const tinygltf::Value& bind = binds.Get(static_cast<int>(b));
      const std::string bind_what = what + ".morphTargetBinds[" + std::to_string(b) + "]";
      VrmBind vb;
      vb.node = Int(bind, "node", bind_what, fail);
      vb.index = Int(bind, "index", bind_what, fail);
      if (vb.node < 0 || vb.index < 0) fail(bind_what + " lacks its node or index");
      vb.weight = std::clamp(Number(bind, "weight", 1.0f), 0.0f, 1.0f);
      e.binds.push_back(vb);
    }
    out->expressions.push_back(std::move(e));
  }
}

VrmResult ReadVrm1(const tinygltf::Value& vrm,
                   const std::function<void(const std::string&)>& fail) {
  VrmResult out;
  out.version = "1.0";
  const tinygltf::Value& expressions = Member(vrm, "expressions");
  ReadVrm1Expressions(Member(expressions, "preset"), true, &out, fail);
  ReadVrm1Expressions(Member(expressions, "custom"), false, &out, fail);
  const tinygltf::Value& head = Member(Member(Member(vrm, "humanoid"), "humanBones"), "head");
  if (head.IsObject()) out.head_node = Int(head, "node", "VRMC_vrm humanoid.humanBones.head", fail);
  return out;
}

}  // namespace

std::string Vrm1PresetName(std::string_view vrm0_preset) {
  static const std::pair<const char*, const char*> kMap[] = {{"a", "aa"},
                                                             {"i", "ih"},
                                                             {"u", "ou"},
                                                             {"e", "ee"},
                                                             {"o", "oh"},
                                                             {"blink", "blink"},
                                                             {"blink_l", "blinkLeft"},
                                                             {"blink_r", "blinkRight"},
                                                             {"joy", "happy"},
                                                             {"angry", "angry"},
                                                             {"sorrow", "sad"},
                                                             {"fun", "relaxed"},
                                                             {"lookup", "lookUp"},
                                                             {"lookdown", "lookDown"},
                                                             {"lookleft", "lookLeft"},
                                                             {"lookright", "lookRight"},
                                                             {"neutral", "neutral"}};
  std::string lower(vrm0_preset);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const auto& [from, to] : kMap) {
    if (lower == from) return to;
  }
  return "";
}

VrmResult ReadVrm(const tinygltf::Model& model,
                  const std::function<void(const std::string&)>& fail) {
  if (auto it = model.extensions.find("VRMC_vrm"); it != model.extensions.end()) {
    return ReadVrm1(it->second, fail);
  }
  if (auto it = model.extensions.find("VRM"); it != model.extensions.end()) {
    return ReadVrm0(it->second, fail);
  }
  return {};
}

}  // namespace avp::gltf
