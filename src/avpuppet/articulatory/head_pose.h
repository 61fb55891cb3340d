// Rigid head motion in 2D: the similarity (scale, in-plane rotation, translation) that carries a
// face from the articulatory model's head frame into the image, estimated from the landmarks
// that speech does not move (eye corners, nose bridge and tip), and its reading as an
// OpenFace-style pose in millimetres.
#pragma once

#include <array>
#include <span>

#include "avpuppet/core/geometry.h"
#include "avpuppet/core/types.h"

namespace avp::articulatory {

// The stable points of the iBUG scheme: the four eye corners and the nasion (top of the nose
// bridge). Speech moves none of them, and they lie at about the same depth, so the similarity
// fitted to them follows the face plane. The paper also used the nose tip; we leave the tip
// (and the rest of the ridge, 28-30) to the articulatory model's out-of-plane rotation
// components: it stands well in front of the eyes, and in the similarity fit a turn or a nod
// leaks into the roll and scale (on the synthetic face, a third of the rotation was lost).
inline constexpr std::array<int, 5> kStablePoints = {
    landmark::kRightEyeOuterCorner, landmark::kRightEyeInnerCorner, landmark::kLeftEyeInnerCorner,
    landmark::kLeftEyeOuterCorner, landmark::kNasion};

// The 2D similarity and its least-squares fit live in core (geometry.h): the landmark models use
// them too.
using avp::FitSimilarity;
using avp::Similarity2;

// Points of `shape` at the given indices.
template <std::size_t N>
std::array<Point2, N> Gather(const Shape68& shape, const std::array<int, N>& indices) {
  std::array<Point2, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = shape[indices[i]];
  return out;
}

// A pinhole camera for turning a 2D similarity into a pose in millimetres. Without calibration
// the focal length follows OpenFace's default (500 px for a 640 px wide image) and the principal
// point is the image centre.
struct Camera {
  double focal_px = 500.0;
  double cx = 320.0;
  double cy = 240.0;

  static Camera ForImage(int width, int height);
};

// The adult outer-eye-corner distance (biocanthal width) that sets the depth scale: about 90 mm.
inline constexpr double kOuterCanthalWidthMm = 90.0;

// OpenFace's pose columns: translation of the head frame's origin in millimetres in camera
// coordinates (x right, y down, z forward) and rotation about the optical axis in radians.
// Depth comes from the apparent size of the outer eye corner distance (weak perspective), so
// Tz is as good as the 90 mm assumption for this face; its changes over a video are exact up
// to that factor.
struct HeadPose {
  double tx_mm = 0.0;
  double ty_mm = 0.0;
  double tz_mm = 0.0;
  double rx_rad = 0.0;  // pitch, positive nods down (set by the articulatory model, see there)
  double ry_rad = 0.0;  // yaw
  double rz_rad = 0.0;  // roll: the similarity's rotation
};

// `head_canthal_width` is the model's outer-eye-corner distance in head-frame units.
HeadPose PoseFromSimilarity(const Similarity2& head_to_image, double head_canthal_width,
                            const Camera& camera);

}  // namespace avp::articulatory
