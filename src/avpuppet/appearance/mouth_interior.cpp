#include "avpuppet/appearance/mouth_interior.h"

#include <array>
#include <cmath>
#include <limits>

namespace avp::appearance {
namespace {

struct Bgr {
  double b = 0, g = 0, r = 0;
  double Luminance() const { return 0.299 * r + 0.587 * g + 0.114 * b; }
};

Bgr At(const Image& image, int x, int y) {
  const std::uint8_t* p = image.row(y) + 3 * x;
  return {double(p[0]), double(p[1]), double(p[2])};
}

// y of the contour through `points` (left to right in x) at column x; the end points' y beyond.
double ContourAt(const std::array<Point2, 5>& points, double x) {
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const Point2& a = points[k];
    const Point2& b = points[k + 1];
    if ((a.x <= x && x <= b.x) || (b.x <= x && x <= a.x)) {
      const double dx = b.x - a.x;
      return dx == 0 ? a.y : a.y + (x - a.x) / dx * (b.y - a.y);
    }
  }
  return std::abs(x - points.front().x) < std::abs(x - points.back().x) ? points.front().y
                                                                        : points.back().y;
}

}  // namespace

double MouthInteriorShown(const Image& image, const Shape68& l,
                          const MouthInteriorOptions& options) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (image.channels() != 3) return kNaN;
  const auto inside = [&](const Point2& p, int margin) {
    return p.x >= margin && p.y >= margin && p.x < image.width() - margin &&
           p.y < image.height() - margin;
  };
  for (int id = landmark::kOuterLipFirst; id <= landmark::kInnerLipLast; ++id)
    if (!inside(l[id], options.margin_px + 1)) return kNaN;
  // The lips' colour across their bodies.
  Bgr lip;
  int samples = 0;
  for (const auto& [from, to] :
       {std::pair{landmark::kUpperLipTop, landmark::kInnerUpperLipMiddle},
        std::pair{landmark::kInnerLowerLipMiddle, landmark::kLowerLipBottom}}) {
    for (const double t : {0.4, 0.5, 0.6}) {
      const Bgr c = At(image, static_cast<int>(std::lround(l[from].x + t * (l[to].x - l[from].x))),
                       static_cast<int>(std::lround(l[from].y + t * (l[to].y - l[from].y))));
      lip.b += c.b, lip.g += c.g, lip.r += c.r;
      ++samples;
    }
  }
  lip.b /= samples, lip.g /= samples, lip.r /= samples;
  const double luminance = lip.Luminance();
  const double lip_redness = lip.r - lip.b;
  const std::array<Point2, 5> upper = {l[60], l[61], l[62], l[63], l[64]};
  const std::array<Point2, 5> lower = {l[60], l[67], l[66], l[65], l[64]};
  const double x0 = l[landmark::kInnerRightCorner].x, x1 = l[landmark::kInnerLeftCorner].x;
  const int first = static_cast<int>(std::ceil(x0 + 0.2 * (x1 - x0)));
  const int last = static_cast<int>(std::floor(x1 - 0.2 * (x1 - x0)));
  if (last - first + 1 < 3) return kNaN;
  int shown = 0;
  for (int x = first; x <= last; ++x) {
    const int top = static_cast<int>(std::floor(ContourAt(upper, x))) - options.margin_px;
    const int bottom = static_cast<int>(std::ceil(ContourAt(lower, x))) + options.margin_px;
    for (int y = std::max(top, 0); y <= std::min(bottom, image.height() - 1); ++y) {
      const Bgr c = At(image, x, y);
      const double v = c.Luminance();
      shown += v < options.dark_fraction * luminance ||
               (v > options.bright_fraction * luminance && c.r - c.b < 0.5 * lip_redness);
    }
  }
  return static_cast<double>(shown) / (last - first + 1);
}

}  // namespace avp::appearance
