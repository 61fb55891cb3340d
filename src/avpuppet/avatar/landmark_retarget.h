// Retargeting in landmark space: the mouth, jaw and brow blendshapes that make the avatar's 68
// landmarks move from its rest as the speaker's moved from theirs, in face-normalised units.
//
// The avatar side (AvatarLandmarkBasis) is measured once: its landmark vertices (the asset's
// landmarks68) at rest and with each blendshape of kRetargetBlendshapes alone at weight 1, seen
// from the front (x to the image's right, y down), in head units: the outer eye corners 100 apart,
// as in the speaker's head frame (articulatory::ToHeadFrame). Morph targets add linearly, so the
// avatar's landmarks at weights w are rest + sum_b w_b D_b exactly (in this front view).
//
// The speaker side is the frame's head-frame shape minus the speaker's closed rest (face_mapping.h
// finds it). Per frame the weights solve the bounded least squares
//   min_w  sum_i c_i |sum_b w_b D_b,i - d_i|^2 + ridge |w|^2,   0 <= w_b <= 1,
//   mouthClose <= jawOpen (ARKit: mouthClose closes the lips over an open jaw),
// over the lips (outer and inner contour, weights `lip_weight`, `inner_lip_weight`), the chin and
// jaw line below the mouth corners (`jaw_weight`) and the brows (`brow_weight`), by cyclic
// coordinate descent started from the previous frame's weights (the problem is strictly convex, so
// the start only saves sweeps). Left and right targets are solved separately: a one-sided smile
// stays one-sided.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/core/face_state.h"
#include "avpuppet/core/types.h"

namespace avp::avatar {

class GltfAvatar;

// The blendshapes the retargeting solves for (the others keep what the mapping gives them).
inline constexpr std::array<Blendshape, 27> kRetargetBlendshapes = {
    Blendshape::kJawOpen,
    Blendshape::kMouthClose,
    Blendshape::kMouthFunnel,
    Blendshape::kMouthPucker,
    Blendshape::kMouthStretchLeft,
    Blendshape::kMouthStretchRight,
    Blendshape::kMouthSmileLeft,
    Blendshape::kMouthSmileRight,
    Blendshape::kMouthFrownLeft,
    Blendshape::kMouthFrownRight,
    Blendshape::kMouthUpperUpLeft,
    Blendshape::kMouthUpperUpRight,
    Blendshape::kMouthLowerDownLeft,
    Blendshape::kMouthLowerDownRight,
    Blendshape::kMouthRollUpper,
    Blendshape::kMouthRollLower,
    Blendshape::kMouthPressLeft,
    Blendshape::kMouthPressRight,
    Blendshape::kMouthShrugUpper,
    Blendshape::kMouthShrugLower,
    Blendshape::kMouthDimpleLeft,
    Blendshape::kMouthDimpleRight,
    Blendshape::kBrowInnerUp,
    Blendshape::kBrowOuterUpLeft,
    Blendshape::kBrowOuterUpRight,
    Blendshape::kBrowDownLeft,
    Blendshape::kBrowDownRight};

struct AvatarLandmarkBasis {
  Shape68 rest;                         // head units, front view
  std::vector<Blendshape> blendshapes;  // those of kRetargetBlendshapes that move a landmark
  std::vector<Shape68> displacement;    // per blendshape: landmarks at weight 1 minus rest

  // Poses `avatar` (which must have landmarks) with each blendshape alone; nullopt without
  // landmarks or when no blendshape moves them. The avatar is left posed at rest.
  static std::optional<AvatarLandmarkBasis> Measure(GltfAvatar& avatar);
};

struct RetargetOptions {
  double lip_weight = 1.0;        // outer lip contour 48-59
  double inner_lip_weight = 2.0;  // inner contour 60-67: the opening a lip-reader watches most
  double jaw_weight = 0.5;        // jaw line 4-12
  double brow_weight = 0.5;       // brows 17-26
  double ridge = 0.5;             // per weight, in squared head units
  int sweeps = 30;                // coordinate descent passes per frame
};

class LandmarkRetarget {
 public:
  LandmarkRetarget(AvatarLandmarkBasis basis, const RetargetOptions& options = {});

  // The weights whose landmarks best match `displacement` (head units, speaker's shape minus
  // their rest), written into `state` for the basis's blendshapes; `start` (the previous frame's
  // state) seeds the descent.
  void Solve(const Shape68& displacement, const FaceState& start, FaceState& state) const;

  // The avatar's landmarks at the weights `state` holds (rest + sum w D), head units.
  Shape68 Landmarks(const FaceState& state) const;
  const AvatarLandmarkBasis& basis() const { return basis_; }

 private:
  AvatarLandmarkBasis basis_;
  RetargetOptions options_;
  std::vector<double> point_weight_;      // per landmark
  std::vector<double> gram_;              // n x n: sum_i c_i D_a,i . D_b,i + ridge on the diagonal
  int jaw_open_ = -1, mouth_close_ = -1;  // indices into the basis
};

// The speaker's side: each frame's head-frame landmarks (articulatory::ToHeadFrame), moved by
// what the manipulations changed through the landmarks' least-squares loadings on the parameters
// over the track (as LipAperture::FromTrack does for the opening alone), minus the speaker's
// closed rest: the median head-frame shape of the frames `closed` marks (face_mapping.h: the
// most closed twentieth of the track's inner-lip opening).
class SpeakerLandmarks {
 public:
  // nullopt with fewer than 20 frames with landmarks or no closed frame among them.
  static std::optional<SpeakerLandmarks> FromTrack(
      const std::vector<articulatory::ParamsRecord>& track, const std::vector<bool>& closed);
  // The frame's displacement from the rest, head units, with `p` its manipulated parameters;
  // nullopt for a frame without landmarks.
  std::optional<Shape68> Displacement(const articulatory::ParamsRecord& record,
                                      const articulatory::Parameters& p) const;
  const Shape68& rest() const { return rest_; }

 private:
  Shape68 rest_;
  Eigen::Matrix<double, 2 * kLandmarkCount, articulatory::kParameterCount> loadings_;
};

}  // namespace avp::avatar
