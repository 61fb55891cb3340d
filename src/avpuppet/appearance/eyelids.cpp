#include "avpuppet/appearance/eyelids.h"

#include <algorithm>
#include <cmath>

#include "avpuppet/core/geometry.h"
#include "avpuppet/core/statistics.h"

namespace avp::appearance {
double EyeOpening(const Shape68& s, Region eye) {
  // dlib order per eye: outer corner, two upper lid points, inner corner, two lower lid points
  // (the right eye 36-41 from the image's left; the left eye 42-47).
  const int b = eye == Region::kEyeLeft ? landmark::kLeftEyeFirst : landmark::kRightEyeFirst;
  const double width = Distance(s[b], s[b + 3]);
  if (!(width > 1e-6)) return 0.0;
  return (Distance(s[b + 1], s[b + 5]) + Distance(s[b + 2], s[b + 4])) / (2.0 * width);
}

LidHeights LidHeightsOf(const Shape68& s, Region eye) {
  const int b = eye == Region::kEyeLeft ? landmark::kLeftEyeFirst : landmark::kRightEyeFirst;
  const Point2 axis = s[b + 3] - s[b];
  const double width = std::hypot(axis.x, axis.y);
  if (!(width > 1e-6)) return {};
  // Distance from the corner line, as a fraction of the width.
  const auto height = [&](int i) {
    const Point2 d = s[i] - s[b];
    return std::abs(d.x * axis.y - d.y * axis.x) / (width * width);
  };
  return {(height(b + 1) + height(b + 2)) / 2.0, (height(b + 4) + height(b + 5)) / 2.0};
}

Eyelids OpenEyeReference(const std::vector<Shape68>& shapes) {
  std::vector<double> left, right;
  for (const Shape68& s : shapes) {
    left.push_back(EyeOpening(s, Region::kEyeLeft));
    right.push_back(EyeOpening(s, Region::kEyeRight));
  }
  return {Median(left), Median(right)};
}

double Eyelids::*EyelidOf(Region eye) {
  return eye == Region::kEyeLeft ? &Eyelids::left : &Eyelids::right;
}

double LandmarkClosure(double opening, double open_reference) {
  if (!(open_reference > 1e-6)) return 0.0;
  return std::clamp(1.0 - opening / open_reference, 0.0, 1.0);
}

}  // namespace avp::appearance
