#include "avpuppet/puppet/framing.h"

#include <cmath>

#include "avpuppet/core/statistics.h"

namespace avp::puppet {

namespace {

using V = render::Vec3;
V Add(V a, V b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V Sub(V a, V b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V Mul(V a, double s) { return {float(a[0] * s), float(a[1] * s), float(a[2] * s)}; }
double Dot(V a, V b) { return double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2]; }
V Cross(V a, V b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V Unit(V a) { return Mul(a, 1.0 / std::sqrt(Dot(a, a))); }

}  // namespace

std::optional<SpeakerFraming> FramingOfTrack(const std::vector<articulatory::ParamsRecord>& track,
                                             int width, int height) {
  std::vector<double> xs, ys, ds;
  for (const articulatory::ParamsRecord& r : track) {
    if (!r.success || !r.has_landmarks) continue;
    const Point2 a = r.landmarks[landmark::kRightEyeOuterCorner];
    const Point2 b = r.landmarks[landmark::kLeftEyeOuterCorner];
    xs.push_back(0.5 * (a.x + b.x));
    ys.push_back(0.5 * (a.y + b.y));
    ds.push_back(std::hypot(b.x - a.x, b.y - a.y));
  }
  if (xs.empty()) return std::nullopt;
  SpeakerFraming f;
  f.width = width;
  f.height = height;
  f.eye_mid = {Median(xs), Median(ys)};
  f.eye_distance = Median(ds);
  return f;
}

render::Camera FrameLike(const render::Camera& camera, const V& right_corner, const V& left_corner,
                         const SpeakerFraming& framing, int height) {
  const double scale = double(height) / framing.height;
  // The speaker's picture scaled to this height, centred across.
  const double u = (framing.eye_mid.x - 0.5 * framing.width) * scale;   // right of centre
  const double v = (framing.eye_mid.y - 0.5 * framing.height) * scale;  // below centre
  const double wanted = framing.eye_distance * scale;
  const double focal = 0.5 * height / std::tan(0.5 * camera.fov_y_deg * M_PI / 180.0);

  const V forward = Unit(Sub(camera.target, camera.eye));
  const V right = Unit(Cross(forward, camera.up));
  const V up = Cross(right, forward);
  const V mid = Mul(Add(right_corner, left_corner), 0.5);
  const V across = Sub(left_corner, right_corner);
  // The corners' separation seen across the view (their depth difference aside).
  const double span = std::hypot(Dot(across, right), Dot(across, up));
  const double depth = focal * span / wanted;
  render::Camera framed = camera;
  // The midpoint sits `depth` ahead of the eye, u right and v below the image centre.
  framed.eye = Add(Sub(Sub(mid, Mul(forward, depth)), Mul(right, u * depth / focal)),
                   Mul(up, v * depth / focal));
  framed.target = Add(framed.eye, Mul(forward, depth));
  const V old_view = Sub(camera.target, camera.eye);
  const double old_distance = std::sqrt(Dot(old_view, old_view));
  framed.near_plane = float(camera.near_plane * depth / old_distance);
  framed.far_plane = float(camera.far_plane * depth / old_distance);
  return framed;
}

}  // namespace avp::puppet
