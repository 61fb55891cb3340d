// Likeness (`--likeness`): the identity modes of an avatar (gltf/identity.h; the ICT face's ten
// PCA modes) fitted to the speaker's face proportions, so that the avatar has the speaker's
// face shape (jaw line, eyes, nose, mouth width) rather than a generic one.
//
// Seen from the front (x to the image's right, y down) the avatar's 68 landmark vertices are
// a + sum_t w_t D_t: a at rest, D_t identity mode t's displacement of them (metres). The speaker's
// closed rest S (head units, avatar/landmark_retarget.h's SpeakerLandmarks) is brought onto them
// by the weighted similarity that fits best, and the weights solve
//   min_w  sum_j c_j |a_j + sum_t w_t D_t,j - T(S_j)|^2 + noise^2 |w|^2,   |w_t| <= limit,
// alternating with T until neither moves: a ridge that takes each mode as N(0, 1), as the modes
// are scaled, against landmark noise of `noise_mm`. c_j weighs the jaw line, nose, eyes and outer
// lips 1, the brows 0.5 (a rest is not a neutral brow) and the inner lips 0 (their opening is the
// expression's, not the face's).
#pragma once

#include <optional>
#include <vector>

#include "avpuppet/core/types.h"
#include "avpuppet/gltf/avatar_asset.h"

namespace avp::avatar {

struct LikenessOptions {
  // The avatar's landmarks as a tracker found them on a front-view render of it at rest (image
  // pixels), where available: the fit then matches what a tracker sees of the avatar, not its
  // landmark vertices, to what the tracker saw of the speaker (a tracker follows the jaw's
  // silhouette and the painted brows, which the vertices only approximate). The offset between
  // the two (after the best similarity) is taken to be the same for every identity (fitting
  // again to a render at the weights found brought 8 talkers' renders no nearer them:
  // docs/measurements.md, "Likeness").
  std::optional<Shape68> seen_at_rest;
  double noise_mm = 1.5;  // landmark noise: the ridge's scale against the modes' unit prior
  double limit = 3.0;     // |w_t| at most (standard deviations of the mode)
  int iterations = 30;
};

struct LikenessFit {
  std::vector<float> weights;  // one per identity target
  // Weighted RMS distance (mm, on the avatar's face) between the avatar's landmarks and the
  // speaker's brought onto them, at rest and with the weights.
  double rms_before_mm = 0.0, rms_after_mm = 0.0;
};

// `face` must have landmarks and `identity` the same layout (gltf::IdentityLayoutMismatch);
// throws std::invalid_argument otherwise.
LikenessFit FitLikeness(const gltf::AvatarAsset& face, const gltf::AvatarAsset& identity,
                        const Shape68& speaker_rest, const LikenessOptions& options = {});

}  // namespace avp::avatar
