// Identity (shape) modes: morph targets that change who the avatar is rather than what it does,
// such as the ICT face's ten identity PCA modes (ict-face-identity.glb: the same primitives and
// vertex layout as ict-face.glb, targets identity000 .. identity009, weights in standard
// deviations of each mode). WithIdentity bakes a weighted sum of them into another asset of the
// same layout, whose own (expression) targets then act on the new face.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "avpuppet/gltf/avatar_asset.h"

namespace avp::gltf {

// Whether `identity` can shape `face`: the same number of primitives, each with the same number
// of vertices. Empty when it can, else a one-line reason (naming both files).
std::string IdentityLayoutMismatch(const AvatarAsset& face, const AvatarAsset& identity);

// `face` with sum_t weights[t] * (identity target t's deltas) added to its rest positions (and
// normals, renormalised), t over identity.targets; the eyeballs' centres move by the mean
// displacement of their primitives' vertices. Throws std::invalid_argument when the layouts
// differ or `weights` does not have one weight per identity target.
AvatarAsset WithIdentity(const AvatarAsset& face, const AvatarAsset& identity,
                         std::span<const float> weights);

}  // namespace avp::gltf
