#include "avpuppet/avatar/face_paint.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "avpuppet/core/types.h"
#include "avpuppet/render/renderer.h"

namespace avp::avatar {
namespace {

struct Point {
  double x = 0, y = 0;
};

double SmoothStep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Distance from q to the closed polygon's outline, negative inside (even-odd rule).
double SignedDistance(const std::vector<Point>& polygon, const Point& q) {
  bool inside = false;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Point& a = polygon[j];
    const Point& b = polygon[i];
    if ((a.y > q.y) != (b.y > q.y) && q.x < (b.x - a.x) * (q.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double length2 = dx * dx + dy * dy;
    const double t =
        length2 > 0 ? std::clamp(((q.x - a.x) * dx + (q.y - a.y) * dy) / length2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(q.x - a.x - t * dx, q.y - a.y - t * dy));
  }
  return inside ? -best : best;
}

// A brow's landmark line, tail first, with each point's arc length along it.
struct BrowLine {
  std::vector<Point> points;
  std::vector<double> start;
  double up = 1.0;  // upwards is +y: the line runs towards +x (the subject's right brow) or -x
  explicit BrowLine(std::vector<Point> line) : points(std::move(line)), start(points.size(), 0.0) {
    for (std::size_t k = 1; k < points.size(); ++k)
      start[k] =
          start[k - 1] + std::hypot(points[k].x - points[k - 1].x, points[k].y - points[k - 1].y);
    up = points.back().x > points.front().x ? 1.0 : -1.0;
  }
  double length() const { return start.back(); }
};

// Where q lies against a brow's line: the arc length of its foot on the line, extended straight
// beyond both ends (negative before the tail, above the length after the inner end), and its
// offset from the line, positive upwards.
struct BrowCoordinates {
  double along = 0, offset = 0;
};
BrowCoordinates AgainstBrow(const BrowLine& brow, const Point& q) {
  BrowCoordinates out;
  const std::vector<Point>& line = brow.points;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    const Point& a = line[k];
    const Point& b = line[k + 1];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double length = std::hypot(dx, dy);
    if (length <= 0) continue;
    double t = ((q.x - a.x) * dx + (q.y - a.y) * dy) / (length * length);
    // Beyond the ends the first and last segments extend straight.
    if (k > 0) t = std::max(t, 0.0);
    if (k + 2 < line.size()) t = std::min(t, 1.0);
    const double fx = a.x + t * dx, fy = a.y + t * dy;
    const double distance = std::hypot(q.x - fx, q.y - fy);
    if (distance < best) {
      best = distance;
      out.along = brow.start[k] + t * length;
      out.offset = brow.up * ((q.y - a.y) * dx - (q.x - a.x) * dy) / length;
    }
  }
  return out;
}

double BrowCover(const BrowLine& line, const Point& q, const FacePaintOptions& o) {
  const double length = line.length();
  if (length <= 0) return 0.0;
  const BrowCoordinates c = AgainstBrow(line, q);
  const double half = o.brow_feather_mm / 2;
  const double thickness = o.brow_lateral_mm + (o.brow_medial_mm - o.brow_lateral_mm) *
                                                   std::clamp(c.along / length, 0.0, 1.0);
  const double along = SmoothStep(0.0, o.brow_tail_mm, c.along) *
                       (1 - SmoothStep(length - half, length + half, c.along));
  const double across =
      (1 - SmoothStep(o.brow_top_mm - half, o.brow_top_mm + half, c.offset)) *
      SmoothStep(o.brow_top_mm - thickness - half, o.brow_top_mm - thickness + half, c.offset);
  return o.brow_coverage * along * across;
}

}  // namespace

std::vector<std::array<float, 3>> PaintFace(const std::vector<gltf::Vec3>& positions,
                                            const std::vector<gltf::Vec3>& landmarks,
                                            const std::array<float, 3>& skin_linear,
                                            double mm_per_unit, const FacePaintOptions& options) {
  std::vector<std::array<float, 3>> out(positions.size(), {1.0f, 1.0f, 1.0f});
  if (landmarks.size() != static_cast<std::size_t>(kLandmarkCount)) return out;
  const auto to_point = [&](const gltf::Vec3& p) {
    return Point{p.x * mm_per_unit, p.y * mm_per_unit};
  };
  const auto front_of = [&](int first, int last) {
    double z = std::numeric_limits<double>::infinity();
    for (int id = first; id <= last; ++id) {
      z = std::min(z, landmarks[static_cast<std::size_t>(id)].z * mm_per_unit);
    }
    return z - options.depth_mm;
  };
  std::vector<Point> lips;
  for (int id = landmark::kOuterLipFirst; id <= landmark::kOuterLipLast; ++id) {
    lips.push_back(to_point(landmarks[static_cast<std::size_t>(id)]));
  }
  // Each brow's line from its tail to its inner end.
  std::vector<Point> right_brow, left_brow;
  for (int id = landmark::kRightBrowFirst; id <= landmark::kRightBrowLast; ++id) {
    right_brow.push_back(to_point(landmarks[static_cast<std::size_t>(id)]));
  }
  for (int id = landmark::kLeftBrowLast; id >= landmark::kLeftBrowFirst; --id) {
    left_brow.push_back(to_point(landmarks[static_cast<std::size_t>(id)]));
  }
  const BrowLine right(std::move(right_brow)), left(std::move(left_brow));
  const double lips_front = front_of(landmark::kOuterLipFirst, landmark::kOuterLipLast);
  const double brows_front = front_of(landmark::kRightBrowFirst, landmark::kLeftBrowLast);

  // Factor that mixes a share of a target colour over the skin, per channel, in linear light.
  const auto factor = [&](const std::array<float, 3>& srgb) {
    std::array<double, 3> f{};
    for (int c = 0; c < 3; ++c) {
      f[c] = render::LinearFromSrgb(srgb[c] / 255.0f) / std::max(skin_linear[c], 1e-4f);
    }
    return f;
  };
  const std::array<double, 3> lip = factor(options.lip_srgb);
  const std::array<double, 3> brow = factor(options.brow_srgb);
  const double half = options.lip_feather_mm / 2;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const Point q = to_point(positions[v]);
    const double z = positions[v].z * mm_per_unit;
    double lip_share = 0, brow_share = 0;
    if (z >= lips_front) lip_share = 1 - SmoothStep(-half, half, SignedDistance(lips, q));
    if (z >= brows_front) {
      brow_share = std::max(BrowCover(right, q, options), BrowCover(left, q, options));
    }
    if (lip_share <= 0 && brow_share <= 0) continue;
    for (int c = 0; c < 3; ++c) {
      const double with_lip = (1 - lip_share) + lip_share * lip[c];
      out[v][c] = static_cast<float>(with_lip * ((1 - brow_share) + brow_share * brow[c]));
    }
  }
  return out;
}

}  // namespace avp::avatar
