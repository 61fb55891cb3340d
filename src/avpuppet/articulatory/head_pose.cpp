#include "avpuppet/articulatory/head_pose.h"

#include <cmath>
#include <stdexcept>

namespace avp::articulatory {

Point2 Similarity2::Apply(Point2 head) const {
  const double c = scale * std::cos(roll), s = scale * std::sin(roll);
  return {c * head.x - s * head.y + tx, s * head.x + c * head.y + ty};
}

Point2 Similarity2::Invert(Point2 image) const {
  const double c = std::cos(roll) / scale, s = std::sin(roll) / scale;
  const double x = image.x - tx, y = image.y - ty;
  return {c * x + s * y, -s * x + c * y};
}

Similarity2 FitSimilarity(std::span<const Point2> from, std::span<const Point2> to) {
  if (from.size() != to.size() || from.size() < 2)
    throw std::invalid_argument("FitSimilarity needs two equal-sized sets of at least 2 points");
  const double n = static_cast<double>(from.size());
  Point2 mean_from, mean_to;
  for (std::size_t i = 0; i < from.size(); ++i) {
    mean_from = mean_from + from[i];
    mean_to = mean_to + to[i];
  }
  mean_from = (1.0 / n) * mean_from;
  mean_to = (1.0 / n) * mean_to;
  // With complex numbers a = from - mean, b = to - mean: the best z = s e^{i roll} is
  // sum(conj(a) b) / sum(|a|^2).
  double dot = 0.0, cross = 0.0, norm = 0.0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Point2 a = from[i] - mean_from, b = to[i] - mean_to;
    dot += a.x * b.x + a.y * b.y;
    cross += a.x * b.y - a.y * b.x;
    norm += a.x * a.x + a.y * a.y;
  }
  if (!(norm > 0.0)) throw std::invalid_argument("FitSimilarity: the source points coincide");
  Similarity2 result;
  result.scale = std::hypot(dot, cross) / norm;
  result.roll = std::atan2(cross, dot);
  if (!(result.scale > 0.0))
    throw std::invalid_argument("FitSimilarity: the target points coincide");
  const Point2 moved = result.Apply(mean_from);
  result.tx = mean_to.x - moved.x;
  result.ty = mean_to.y - moved.y;
  return result;
}

Camera Camera::ForImage(int width, int height) {
  Camera camera;
  camera.focal_px = 500.0 * width / 640.0;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  return camera;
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

}  // namespace avp::articulatory
