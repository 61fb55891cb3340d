#include "avpuppet/gltf/morph.h"

#include <cmath>
#include <stdexcept>

namespace avp::gltf {

std::vector<float> TargetWeights(const AvatarAsset& asset,
                                 const std::map<std::string, float>& named,
                                 std::vector<std::string>* unknown) {
  std::vector<float> weights(asset.targets.size());
  for (std::size_t i = 0; i < asset.targets.size(); ++i) {
    weights[i] = asset.targets[i].default_weight;
  }
  for (const auto& [name, weight] : named) {
    if (asset.FindExpression(name) != nullptr) continue;
    bool found = false;
    for (std::size_t i = 0; i < asset.targets.size(); ++i) {
      if (asset.targets[i].name == name) {
        weights[i] = weight;
        found = true;
      }
    }
    if (!found && unknown != nullptr) unknown->push_back(name);
  }
  for (const auto& [name, weight] : named) {
    const Expression* expression = asset.FindExpression(name);
    if (expression == nullptr) continue;
    const float w = expression->is_binary ? (weight > 0.5f ? 1.0f : 0.0f) : weight;
    for (const Expression::Bind& bind : expression->binds) {
      weights[static_cast<std::size_t>(bind.target)] += w * bind.weight;
    }
  }
  return weights;
}

Morpher::Morpher(const AvatarAsset& asset) : asset_(asset), state_(asset.primitives.size()) {
  for (std::size_t i = 0; i < state_.size(); ++i) {
    const Primitive& p = asset.primitives[i];
    state_[i].positions = p.positions;
    state_[i].normals = p.normals;
    state_[i].is_touched.assign(p.positions.size(), 0);
  }
}

void Morpher::Apply(std::span<const float> weights) {
  if (weights.size() != asset_.targets.size()) {
    throw std::invalid_argument("Morpher::Apply: " + std::to_string(weights.size()) +
                                " weights for " + std::to_string(asset_.targets.size()) +
                                " morph targets");
  }
  moved_ = 0;
  for (std::size_t i = 0; i < state_.size(); ++i) {
    const Primitive& base = asset_.primitives[i];
    PrimitiveState& s = state_[i];
    for (std::uint32_t v : s.touched) {
      s.positions[v] = base.positions[v];
      s.normals[v] = base.normals[v];
      s.is_touched[v] = 0;
    }
    s.touched.clear();
    for (const TargetDeltas& t : base.morphs) {
      const float w = weights[static_cast<std::size_t>(t.target)];
      if (w == 0.0f) continue;
      for (const TargetDeltas::MovedVertex& d : t.moved) {
        const std::uint32_t v = d.vertex;
        if (!s.is_touched[v]) {
          s.is_touched[v] = 1;
          s.touched.push_back(v);
        }
        Vec3& p = s.positions[v];
        p.x += w * d.position_delta.x;
        p.y += w * d.position_delta.y;
        p.z += w * d.position_delta.z;
        Vec3& nr = s.normals[v];
        nr.x += w * d.normal_delta.x;
        nr.y += w * d.normal_delta.y;
        nr.z += w * d.normal_delta.z;
      }
    }
    for (std::uint32_t v : s.touched) {
      Vec3& nr = s.normals[v];
      const float length = std::sqrt(nr.x * nr.x + nr.y * nr.y + nr.z * nr.z);
      // Deltas that cancel the normal leave it undefined: keep the base normal's direction.
      if (length > 1e-12f) {
        nr = {nr.x / length, nr.y / length, nr.z / length};
      } else {
        nr = base.normals[v];
      }
    }
    moved_ += s.touched.size();
  }
}

std::vector<MorphedPrimitive> Morph(const AvatarAsset& asset, std::span<const float> weights) {
  Morpher morpher(asset);
  morpher.Apply(weights);
  std::vector<MorphedPrimitive> out(asset.primitives.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].positions.assign(morpher.positions(i).begin(), morpher.positions(i).end());
    out[i].normals.assign(morpher.normals(i).begin(), morpher.normals(i).end());
  }
  return out;
}

}  // namespace avp::gltf
