// Rigid head motion. In 2D: the similarity (scale, in-plane rotation, translation) that carries a
// face from the articulatory model's head frame into the image, estimated from the landmarks
// that speech does not move (eye corners, nose bridge), which normalises shapes. In 3D: the
// OpenFace-style pose (rotation in radians, translation in millimetres) of a rigid face template
// fitted to the landmarks through a pinhole camera (FitHeadPose), which is what the params
// table's pose columns and the avatar's head motion are.
#pragma once

#include <array>
#include <span>
#include <string>

#include "avpuppet/articulatory/face_template.h"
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

// The adult outer-eye-corner distance (biocanthal width) that sets the depth scale: about 90 mm.
inline constexpr double kOuterCanthalWidthMm = 90.0;

// A pinhole camera for turning a 2D similarity into a pose in millimetres. Without calibration
// the focal length follows OpenFace's default (500 px for a 640 px wide image) and the principal
// point is the image centre.
struct Camera {
  double focal_px = 500.0;
  double cx = 320.0;
  double cy = 240.0;

  static Camera ForImage(int width, int height);
};

// Without a calibration, how far from the camera a face is taken to be. The focal length of a
// video is unknown (and a crop or a zoom changes it), but the perspective the pose fit must
// undo depends only on the face's depth against its distance: a face filmed for lip-reading is
// at half a metre (a webcam) to a few metres (a studio). On the ICT renders (puppet's
// head_pose_data_test) OpenFace's default focal length, which puts a face that fills the frame
// 25-35 cm away, read a 30-degree turn as 20.
inline constexpr double kAssumedFaceDistanceMm = 1000.0;

// `camera` with the focal length at which `face`'s outer eye corners (kOuterCanthalWidthMm
// apart) appear at kAssumedFaceDistanceMm; unchanged when the corners coincide.
Camera WithFocalForFace(Camera camera, const Shape68& face);

// A video's frame size, pixels.
struct ImageSize {
  int width = 0;
  int height = 0;
};

// The camera of an uncalibrated video of that size whose first face is `first_face`: the
// principal point at the image centre, the focal length from that face (WithFocalForFace);
// without a face, Camera::ForImage's. What the head pose of a video is computed with, and what
// `avpuppet track` records beside its table so that the table gives the video's pose.
Camera VideoCamera(ImageSize size, const Shape68* first_face);

// How VideoCamera chooses the focal length, in words (for a table's sidecar).
std::string VideoFocalRule();

// OpenFace's pose columns: where the head frame's origin is, in millimetres in camera coordinates
// (x right, y down, z forward), and the head's rotation in radians as Euler angles in OpenFace's
// convention: camera_from_head = Rx(rx) * Ry(ry) * Rz(rz), with the head frame's axes those of
// the camera when the face looks straight into it (face_template.h). From FitHeadPose the origin
// is the neck pivot of the face template; from PoseFromSimilarity the 2D head frame's origin, at
// a depth set by the 90 mm canthal width, with roll only.
struct HeadPose {
  double tx_mm = 0.0;
  double ty_mm = 0.0;
  double tz_mm = 0.0;
  double rx_rad = 0.0;  // pitch: positive nods down (the nose tip moves down in the image)
  double ry_rad = 0.0;  // yaw: positive turns to the subject's right (the nose tip moves left)
  double rz_rad = 0.0;  // roll: positive turns clockwise in the image
};

// Row-major 3x3 rotation.
using Rotation3 = std::array<double, 9>;
// camera_from_head of a pose's Euler angles, and back (ry in [-pi/2, pi/2]).
Rotation3 CameraFromHead(const HeadPose& pose);
void SetEulerAngles(const Rotation3& camera_from_head, HeadPose* pose);

// `head_canthal_width` is the model's outer-eye-corner distance in head-frame units.
HeadPose PoseFromSimilarity(const Similarity2& head_to_image, double head_canthal_width,
                            const Camera& camera);

// How much each landmark counts in FitHeadPose (squared reprojection error weights). Full weight
// for what neither speech nor the lids move and what is rigid bone or cartilage: the eye corners
// and the nose (ridge 27-30, base 31-35). Less for the brows (they rise) and the lids (they
// blink); little for the face outline, whose tracked points are the silhouette, which slides over
// the face as it turns, and none for the mouth, whose shape is speech.
inline constexpr std::array<double, kLandmarkCount> kHeadPoseWeights = [] {
  std::array<double, kLandmarkCount> w{};
  for (int i = 0; i <= 16; ++i) w[i] = 0.1;   // outline
  for (int i = 17; i <= 26; ++i) w[i] = 0.3;  // brows
  for (int i = 27; i <= 35; ++i) w[i] = 1.0;  // nose
  for (int i = 36; i <= 47; ++i) w[i] = 0.3;  // lids
  for (int i : {36, 39, 42, 45}) w[i] = 1.0;  // eye corners
  return w;
}();

struct HeadPoseFitOptions {
  std::array<double, kLandmarkCount> weights = kHeadPoseWeights;  // >= 0, some > 0
  // The rigid face, head frame, mm (face_template.h's frame); must outlive the fit.
  const std::array<Point3, kLandmarkCount>* face = &kFaceTemplateMm;
  int max_iterations = 50;  // Levenberg-Marquardt steps at most
};

struct HeadPoseFit {
  HeadPose pose;
  double rms_px = 0.0;  // weighted RMS reprojection error of the template, pixels
  int iterations = 0;
  bool converged = false;  // the last step moved the pose by less than 1e-8 (rad, mm / 1000)
};

// The rigid pose of the face template (face_template.h) whose perspective projection through
// `camera` best fits `landmarks` (weighted least squares, Levenberg-Marquardt from the 2D
// similarity's roll and weak-perspective depth). The landmarks should have speech taken out
// (the model's deformation subtracted, as ComputeParams does): the template's mouth is closed.
// Throws std::invalid_argument for a non-finite landmark or weights with nothing to fit.
HeadPoseFit FitHeadPose(const Shape68& landmarks, const Camera& camera,
                        const HeadPoseFitOptions& options = {});

}  // namespace avp::articulatory
