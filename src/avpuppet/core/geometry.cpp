#include "avpuppet/core/geometry.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace avp {

Box BoundingBox(std::span<const Point2> points) {
  if (points.empty()) return {};
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  for (const Point2& p : points) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  return {min_x, min_y, max_x - min_x, max_y - min_y};
}

double IntersectionOverUnion(const Box& a, const Box& b) {
  if (a.Empty() || b.Empty()) return 0.0;
  const double w = std::min(a.Right(), b.Right()) - std::max(a.left, b.left);
  const double h = std::min(a.Bottom(), b.Bottom()) - std::max(a.top, b.top);
  if (w <= 0 || h <= 0) return 0.0;
  const double inter = w * h;
  return inter / (a.Area() + b.Area() - inter);
}

double Distance(Point2 a, Point2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

double InterocularDistance(const Shape68& shape) {
  return Distance(shape[landmark::kRightEyeOuterCorner], shape[landmark::kLeftEyeOuterCorner]);
}

double MeanPointDistance(const Shape68& a, const Shape68& b) {
  double sum = 0.0;
  for (int i = 0; i < kLandmarkCount; ++i) sum += Distance(a[i], b[i]);
  return sum / kLandmarkCount;
}

double NormalisedMeanError(const Shape68& estimate, const Shape68& reference) {
  const double d = InterocularDistance(reference);
  assert(d > 0);
  return MeanPointDistance(estimate, reference) / d;
}

ScaleTranslation FitScaleTranslation(std::span<const Point2> model,
                                     std::span<const Point2> observed) {
  assert(model.size() == observed.size() && !model.empty());
  const double n = static_cast<double>(model.size());
  Point2 mean_m, mean_o;
  for (std::size_t i = 0; i < model.size(); ++i) {
    mean_m = mean_m + model[i];
    mean_o = mean_o + observed[i];
  }
  mean_m = (1.0 / n) * mean_m;
  mean_o = (1.0 / n) * mean_o;
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Point2 m = model[i] - mean_m, o = observed[i] - mean_o;
    num += m.x * o.x + m.y * o.y;
    den += m.x * m.x + m.y * m.y;
  }
  ScaleTranslation fit;
  fit.scale = den > 0 ? num / den : 1.0;
  fit.translation = mean_o - fit.scale * mean_m;
  return fit;
}

bool BoxMatchesShape(const Box& box, const Shape68& truth) {
  const Box extent = BoundingBox(truth);
  const Point2 c = box.Center();
  if (c.x < extent.left || c.x > extent.Right() || c.y < extent.top || c.y > extent.Bottom())
    return false;
  const double side = std::max(box.width, box.height);
  const double truth_side = std::max(extent.width, extent.height);
  return side > 0.5 * truth_side && side < 2.0 * truth_side;
}

Box AdjustBox(const Box& box, const BoxAdjustment& a) {
  const Point2 c = box.Center();
  const double w = box.width * a.scale_x, h = box.height * a.scale_y;
  const double cx = c.x + a.dx * box.width, cy = c.y + a.dy * box.height;
  return {cx - 0.5 * w, cy - 0.5 * h, w, h};
}

Point2 Similarity2::Apply(Point2 from) const {
  const double c = scale * std::cos(roll), s = scale * std::sin(roll);
  return {c * from.x - s * from.y + tx, s * from.x + c * from.y + ty};
}

Point2 Similarity2::Invert(Point2 to) const {
  const double c = std::cos(roll) / scale, s = std::sin(roll) / scale;
  const double x = to.x - tx, y = to.y - ty;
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

}  // namespace avp
