#include "avpuppet/articulatory/head_pose.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace avp::articulatory {

Camera Camera::ForImage(int width, int height) {
  Camera camera;
  camera.focal_px = 500.0 * width / 640.0;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  return camera;
}

Camera WithFocalForFace(Camera camera, const Shape68& face) {
  const Point2 r = face[landmark::kRightEyeOuterCorner], l = face[landmark::kLeftEyeOuterCorner];
  const double eye_distance_px = std::hypot(l.x - r.x, l.y - r.y);
  if (eye_distance_px > 0.0 && std::isfinite(eye_distance_px))
    camera.focal_px = kAssumedFaceDistanceMm * eye_distance_px / kOuterCanthalWidthMm;
  return camera;
}

Camera VideoCamera(ImageSize size, const Shape68* first_face) {
  const Camera camera = Camera::ForImage(size.width, size.height);
  return first_face ? WithFocalForFace(camera, *first_face) : camera;
}

std::string VideoFocalRule() {
  char text[160];
  std::snprintf(text, sizeof text,
                "the first face's outer eye corners (%.0f mm apart) at %.0f mm from the camera",
                kOuterCanthalWidthMm, kAssumedFaceDistanceMm);
  return text;
}

HeadPose PoseFromSimilarity(const Similarity2& head_to_image, double head_canthal_width,
                            const Camera& camera) {
  // One head unit is kOuterCanthalWidthMm / head_canthal_width mm and appears as `scale` px, so
  // at depth Z: scale = f * mm_per_unit / Z.
  const double mm_per_unit = kOuterCanthalWidthMm / head_canthal_width;
  HeadPose pose;
  pose.tz_mm = camera.focal_px * mm_per_unit / head_to_image.scale;
  pose.tx_mm = (head_to_image.tx - camera.cx) * pose.tz_mm / camera.focal_px;
  pose.ty_mm = (head_to_image.ty - camera.cy) * pose.tz_mm / camera.focal_px;
  pose.rz_rad = head_to_image.roll;
  return pose;
}

namespace {

using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;

Matrix3 ToEigen(const Rotation3& r) {
  Matrix3 m;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) m(row, col) = r[static_cast<std::size_t>(3 * row + col)];
  return m;
}

Rotation3 FromEigen(const Matrix3& m) {
  Rotation3 r{};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) r[static_cast<std::size_t>(3 * row + col)] = m(row, col);
  return r;
}

Matrix3 Skew(const Vector3& v) {
  Matrix3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// exp([w]x): Rodrigues.
Matrix3 RotationOfVector(const Vector3& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Matrix3::Identity() + Skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

struct PoseState {
  Matrix3 rotation;     // camera_from_head
  Vector3 translation;  // mm, camera frame
};

// Weighted squared reprojection error; +inf when a used point is at or behind the camera.
double Cost(const PoseState& s, const Shape68& landmarks, const Camera& camera,
            const HeadPoseFitOptions& options) {
  const std::array<double, kLandmarkCount>& weights = options.weights;
  double cost = 0.0;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const double w = weights[static_cast<std::size_t>(i)];
    if (w <= 0.0) continue;
    const Point3& t = (*options.face)[static_cast<std::size_t>(i)];
    const Vector3 p = s.rotation * Vector3(t.x, t.y, t.z) + s.translation;
    if (!(p.z() > 1.0)) return std::numeric_limits<double>::infinity();
    const double u = camera.cx + camera.focal_px * p.x() / p.z() - landmarks[i].x;
    const double v = camera.cy + camera.focal_px * p.y() / p.z() - landmarks[i].y;
    cost += w * (u * u + v * v);
  }
  return cost;
}

// The start: the template's face plane fitted by a 2D similarity (roll, scale), at the depth
// where that scale is the projection's.
PoseState InitialPose(const Shape68& landmarks, const Camera& camera,
                      const HeadPoseFitOptions& options) {
  const std::array<double, kLandmarkCount>& weights = options.weights;
  std::vector<Point2> from, to;
  double z_face = 0.0, total = 0.0;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const double w = weights[static_cast<std::size_t>(i)];
    if (w <= 0.0) continue;
    const Point3& t = (*options.face)[static_cast<std::size_t>(i)];
    from.push_back({t.x, t.y});
    to.push_back(landmarks[i]);
    z_face += w * t.z;
    total += w;
  }
  z_face /= total;
  const Similarity2 s = FitSimilarity(from, to);
  PoseState state;
  state.rotation = Eigen::AngleAxisd(s.roll, Vector3::UnitZ()).toRotationMatrix();
  // The face's points lie at depth Z = f / scale; the origin (the neck pivot) behind them.
  const double depth = camera.focal_px / s.scale;
  state.translation = {(s.tx - camera.cx) * depth / camera.focal_px,
                       (s.ty - camera.cy) * depth / camera.focal_px, depth - z_face};
  return state;
}

}  // namespace

Rotation3 CameraFromHead(const HeadPose& pose) {
  const Matrix3 r = (Eigen::AngleAxisd(pose.rx_rad, Vector3::UnitX()) *
                     Eigen::AngleAxisd(pose.ry_rad, Vector3::UnitY()) *
                     Eigen::AngleAxisd(pose.rz_rad, Vector3::UnitZ()))
                        .toRotationMatrix();
  return FromEigen(r);
}

void SetEulerAngles(const Rotation3& camera_from_head, HeadPose* pose) {
  // R = Rx Ry Rz: R(0,2) = sin ry, R(1,2) = -sin rx cos ry, R(2,2) = cos rx cos ry,
  // R(0,1) = -cos ry sin rz, R(0,0) = cos ry cos rz.
  const Matrix3 r = ToEigen(camera_from_head);
  pose->ry_rad = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
  pose->rx_rad = std::atan2(-r(1, 2), r(2, 2));
  pose->rz_rad = std::atan2(-r(0, 1), r(0, 0));
}

HeadPoseFit FitHeadPose(const Shape68& landmarks, const Camera& camera,
                        const HeadPoseFitOptions& options) {
  int used = 0;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const double w = options.weights[static_cast<std::size_t>(i)];
    if (!(w >= 0.0) || !std::isfinite(w))
      throw std::invalid_argument("FitHeadPose: the weight of landmark " + std::to_string(i) +
                                  " is not a finite number >= 0");
    if (w == 0.0) continue;
    ++used;
    if (!std::isfinite(landmarks[i].x) || !std::isfinite(landmarks[i].y))
      throw std::invalid_argument("FitHeadPose: landmark " + std::to_string(i) + " is not finite");
  }
  if (!options.face) throw std::invalid_argument("FitHeadPose: no face template");
  if (used < 4) throw std::invalid_argument("FitHeadPose: fewer than 4 landmarks with weight");
  if (!(camera.focal_px > 0.0))
    throw std::invalid_argument("FitHeadPose: the focal length must be positive");

  // Levenberg-Marquardt on 6 parameters: a rotation vector applied on the left of the current
  // rotation, and the translation.
  PoseState state = InitialPose(landmarks, camera, options);
  double cost = Cost(state, landmarks, camera, options);
  double lambda = 1e-3;
  HeadPoseFit fit;
  for (fit.iterations = 0; fit.iterations < options.max_iterations; ++fit.iterations) {
    Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> jtr = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i = 0; i < kLandmarkCount; ++i) {
      const double w = options.weights[static_cast<std::size_t>(i)];
      if (w <= 0.0) continue;
      const Point3& t = (*options.face)[static_cast<std::size_t>(i)];
      const Vector3 q = state.rotation * Vector3(t.x, t.y, t.z);
      const Vector3 p = q + state.translation;
      const double iz = 1.0 / p.z(), f = camera.focal_px;
      const Eigen::Vector2d r(camera.cx + f * p.x() * iz - landmarks[i].x,
                              camera.cy + f * p.y() * iz - landmarks[i].y);
      Eigen::Matrix<double, 2, 3> d_proj;  // d(u, v) / dp
      d_proj << f * iz, 0.0, -f * p.x() * iz * iz, 0.0, f * iz, -f * p.y() * iz * iz;
      Eigen::Matrix<double, 3, 6> d_point;  // dp / d(w, t): d(exp([w]) q) / dw = -[q]x
      d_point << -Skew(q), Matrix3::Identity();
      const Eigen::Matrix<double, 2, 6> j = d_proj * d_point;
      jtj += w * j.transpose() * j;
      jtr += w * j.transpose() * r;
    }
    bool improved = false;
    Eigen::Matrix<double, 6, 1> step;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::Matrix<double, 6, 6> a = jtj;
      a.diagonal() *= 1.0 + lambda;
      step = a.ldlt().solve(-jtr);
      PoseState next;
      next.rotation = RotationOfVector(step.head<3>()) * state.rotation;
      next.translation = state.translation + step.tail<3>();
      const double next_cost = Cost(next, landmarks, camera, options);
      if (next_cost <= cost) {
        state = next;
        cost = next_cost;
        lambda = std::max(lambda / 10.0, 1e-9);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    const double moved = std::max(step.head<3>().norm(), step.tail<3>().norm() / 1000.0);
    // No step that lowers the cost even with a large damping: at the minimum too.
    if (!improved || moved < 1e-8) {
      fit.converged = true;
      break;
    }
  }
  double total = 0.0;
  for (double w : options.weights) total += w;
  fit.rms_px = std::sqrt(cost / total);
  SetEulerAngles(FromEigen(state.rotation), &fit.pose);
  fit.pose.tx_mm = state.translation.x();
  fit.pose.ty_mm = state.translation.y();
  fit.pose.tz_mm = state.translation.z();
  return fit;
}

}  // namespace avp::articulatory
