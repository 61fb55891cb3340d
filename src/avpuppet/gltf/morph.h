// The CPU morph of an AvatarAsset: positions and normals of every primitive for a set of target
// weights, base + sum(weight * delta), normals renormalised.
//
// A Morpher keeps the deformed arrays between calls and, on each Apply, restores only the
// vertices the previous call moved and adds only the deltas of non-zero weights, so a frame costs
// in proportion to the vertices that move (a few targets of a face), not to the mesh. Not thread
// safe: one Morpher per thread; the asset it reads must outlive it.
#pragma once

#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "avpuppet/gltf/avatar_asset.h"

namespace avp::gltf {

// One weight per AvatarAsset::targets entry: the targets' default weights, then every target
// named in `named` set to its weight (all targets of that name, in every mesh), then every
// expression named in `named` adding weight * bind weight to its targets (a name that is both,
// as targets named after their VRM binding are, is the expression). Names that are neither a
// target nor an expression are appended to `unknown` when given, else ignored.
std::vector<float> TargetWeights(const AvatarAsset& asset,
                                 const std::map<std::string, float>& named,
                                 std::vector<std::string>* unknown = nullptr);

class Morpher {
 public:
  explicit Morpher(const AvatarAsset& asset);

  // Deforms every primitive for `weights` (one per target; throws std::invalid_argument on a
  // size mismatch). Zero weights cost nothing.
  void Apply(std::span<const float> weights);

  // The deformed arrays of primitive `i` (AvatarAsset::primitives), valid until the next Apply.
  std::span<const Vec3> positions(std::size_t i) const { return state_[i].positions; }
  std::span<const Vec3> normals(std::size_t i) const { return state_[i].normals; }

  // Vertices the last Apply moved or re-normalised, over all primitives.
  std::size_t moved_vertices() const { return moved_; }

 private:
  struct PrimitiveState {
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;
    std::vector<std::uint32_t> touched;    // vertices that differ from the base
    std::vector<std::uint8_t> is_touched;  // per vertex
  };
  const AvatarAsset& asset_;
  std::vector<PrimitiveState> state_;
  std::size_t moved_ = 0;
};

struct MorphedPrimitive {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
};

// One-off form: the deformed copy of every primitive. Use a Morpher for animation.
std::vector<MorphedPrimitive> Morph(const AvatarAsset& asset, std::span<const float> weights);

}  // namespace avp::gltf
