#include "avpuppet/gltf/identity.h"

#include <cmath>
#include <stdexcept>

namespace avp::gltf {

std::string IdentityLayoutMismatch(const AvatarAsset& face, const AvatarAsset& identity) {
  const std::string names = identity.source.filename().string() + " cannot shape " +
                            face.source.filename().string() + ": ";
  if (face.primitives.size() != identity.primitives.size())
    return names + std::to_string(identity.primitives.size()) + " primitives against " +
           std::to_string(face.primitives.size());
  for (std::size_t p = 0; p < face.primitives.size(); ++p)
    if (face.primitives[p].positions.size() != identity.primitives[p].positions.size())
      return names + "primitive " + std::to_string(p) + " has " +
             std::to_string(identity.primitives[p].positions.size()) + " vertices against " +
             std::to_string(face.primitives[p].positions.size());
  return {};
}

AvatarAsset WithIdentity(const AvatarAsset& face, const AvatarAsset& identity,
                         std::span<const float> weights) {
  if (const std::string mismatch = IdentityLayoutMismatch(face, identity); !mismatch.empty())
    throw std::invalid_argument(mismatch);
  if (weights.size() != identity.targets.size())
    throw std::invalid_argument("WithIdentity: " + std::to_string(weights.size()) +
                                " weights for " + std::to_string(identity.targets.size()) +
                                " identity targets");
  AvatarAsset out = face;
  // Per primitive, the displacement of every vertex (mesh space), for the eyeballs' centres.
  std::vector<std::vector<Vec3>> moved(out.primitives.size());
  for (std::size_t p = 0; p < out.primitives.size(); ++p) {
    Primitive& prim = out.primitives[p];
    moved[p].assign(prim.positions.size(), Vec3{});
    bool normals_changed = false;
    for (const TargetDeltas& deltas : identity.primitives[p].morphs) {
      const float w = weights[std::size_t(deltas.target)];
      if (w == 0.0f) continue;
      for (const TargetDeltas::MovedVertex& m : deltas.moved) {
        Vec3& d = moved[p][m.vertex];
        d.x += w * m.position_delta.x, d.y += w * m.position_delta.y, d.z += w * m.position_delta.z;
        Vec3& n = prim.normals[m.vertex];
        if (m.normal_delta.x != 0 || m.normal_delta.y != 0 || m.normal_delta.z != 0) {
          n.x += w * m.normal_delta.x, n.y += w * m.normal_delta.y, n.z += w * m.normal_delta.z;
          normals_changed = true;
        }
      }
    }
    for (std::size_t v = 0; v < prim.positions.size(); ++v) {
      prim.positions[v].x += moved[p][v].x;
      prim.positions[v].y += moved[p][v].y;
      prim.positions[v].z += moved[p][v].z;
    }
    if (normals_changed)
      for (Vec3& n : prim.normals) {
        const float length = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
        if (length > 0) n.x /= length, n.y /= length, n.z /= length;
      }
  }
  for (std::optional<Eyeball>* eye : {&out.left_eye, &out.right_eye}) {
    if (!*eye) continue;
    double sum[3] = {0, 0, 0};
    std::size_t count = 0;
    for (const int p : (*eye)->primitives)
      for (const Vec3& d : moved[std::size_t(p)])
        sum[0] += d.x, sum[1] += d.y, sum[2] += d.z, ++count;
    if (count == 0) continue;
    (*eye)->centre.x += float(sum[0] / double(count));
    (*eye)->centre.y += float(sum[1] / double(count));
    (*eye)->centre.z += float(sum[2] / double(count));
  }
  return out;
}

}  // namespace avp::gltf
