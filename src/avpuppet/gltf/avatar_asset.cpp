#include "avpuppet/gltf/avatar_asset.h"

namespace avp::gltf {

Mat4 Mat4::operator*(const Mat4& right) const {
  Mat4 out;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      float sum = 0;
      for (int k = 0; k < 4; ++k) sum += m[k * 4 + r] * right.m[c * 4 + k];
      out.m[c * 4 + r] = sum;
    }
  }
  return out;
}

Vec3 Mat4::TransformPoint(const Vec3& p) const {
  return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12],
          m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
          m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

Vec3 Mat4::TransformDirection(const Vec3& d) const {
  return {m[0] * d.x + m[4] * d.y + m[8] * d.z, m[1] * d.x + m[5] * d.y + m[9] * d.z,
          m[2] * d.x + m[6] * d.y + m[10] * d.z};
}

int AvatarAsset::FindTarget(std::string_view name) const {
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (targets[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

const Expression* AvatarAsset::FindExpression(std::string_view name) const {
  for (const Expression& e : expressions) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::size_t AvatarAsset::MovedVertexCount(int target) const {
  std::size_t moved = 0;
  for (const Primitive& p : primitives) {
    for (const TargetDeltas& d : p.morphs) {
      if (d.target != target) continue;
      for (const TargetDeltas::MovedVertex& m : d.moved) {
        const Vec3& v = m.position_delta;
        if (v.x != 0 || v.y != 0 || v.z != 0) ++moved;
      }
    }
  }
  return moved;
}

std::size_t AvatarAsset::VertexCount() const {
  std::size_t n = 0;
  for (const Primitive& p : primitives) n += p.positions.size();
  return n;
}

std::size_t AvatarAsset::TriangleCount() const {
  std::size_t n = 0;
  for (const Primitive& p : primitives) n += p.indices.size() / 3;
  return n;
}

}  // namespace avp::gltf
