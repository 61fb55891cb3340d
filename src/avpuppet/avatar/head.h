// The project's own articulatory head, generated in code (no external mesh): skin with lips as
// one surface around the mouth opening, a jaw that rotates about the condyle axis, upper and
// lower teeth, a dark mouth cavity, eyeballs with lids that rotate over them, brows, and a
// tongue built on a centreline whose control points the five tongue parameters move.
//
// Head frame, millimetres: x to the avatar's left (the viewer's right in a front view), y up,
// z out of the face towards the viewer; the origin is the centre of the skull ellipsoid.
#pragma once

#include <array>
#include <memory>
#include <utility>
#include <vector>

#include "avpuppet/core/face_state.h"
#include "avpuppet/render/renderer.h"

namespace avp::avatar {

// What the avatar can do, in physical units.
struct AvatarControls {
  double jaw_deg = 0.0;          // jaw rotation about the condyles; 0 closed, + opens (max ~28)
  double lip_rounding = 0.0;     // -1 spread .. 0 rest .. +1 rounded and protruded
  double lip_closing = 0.0;      // 0 .. 1: the lower lip rises against the upper one
  double upper_lip_raise = 0.0;  // mm, + up
  double brow_raise = 0.0;       // mm, + up
  Eyelids eyelid;                // the avatar's own left and right eye: 0 open .. 1 closed
  Tongue tongue;                 // Badin's units (core/face_controls.h)
  HeadMotion head;
};

// The parts, each a triangle mesh in the head frame (already posed by Pose()).
struct HeadMeshes {
  render::Mesh skin;   // face, skull, lips, brows, and the mouth's inside (vertex colours)
  render::Mesh eyes;   // both eyeballs (sclera, iris, pupil)
  render::Mesh lids;   // upper and lower lids of both eyes
  render::Mesh brows;  // two ribbons on the brow ridges
  render::Mesh teeth;  // upper and lower
  render::Mesh tongue;
  render::Mesh neck;
  std::size_t TriangleCount() const;
};

// Measurements of the posed head, for tests and for checking the transfer.
struct HeadMeasures {
  double lip_gap_mm = 0.0;         // inner-lip opening at the midline
  double mouth_width_mm = 0.0;     // between the lip corners
  double tongue_outside_mm = 0.0;  // how far any tongue point is outside the mouth cavity (0: in)
  Eyelids lid_cover;               // fraction of each eyeball's front covered
};

class Head {
 public:
  struct Options {
    int rings = 44;     // skin rings from the lips to the back of the head
    int segments = 96;  // around each ring
  };
  Head() : Head(Options{}) {}
  explicit Head(const Options& options);

  // Poses every part for `controls` (head motion excluded: that is the model matrix, see
  // HeadModelMatrix). The returned meshes stay valid until the next call.
  const HeadMeshes& Pose(const AvatarControls& controls);
  HeadMeasures Measure(const AvatarControls& controls);
  // The outer eye corners (the lids' outer ends, where a landmark tracker puts points 36 and 45)
  // of the head at rest, head frame: the subject's right, then left.
  static std::pair<render::Vec3, render::Vec3> RestOuterEyeCorners();

  struct Rest;  // rest geometry and rig weights (head.cpp)

 private:
  std::shared_ptr<const Rest> rest_;
  HeadMeshes posed_;
};

// Column-major 4x4 matrix placing the head frame in the world for `motion`.
std::array<float, 16> HeadModelMatrix(const HeadMotion& motion);

}  // namespace avp::avatar
