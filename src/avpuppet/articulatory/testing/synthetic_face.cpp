#include "avpuppet/articulatory/testing/synthetic_face.h"

#include <cmath>
#include <numbers>

namespace avp::articulatory::testing {

using namespace landmark;

// The mouth's four corners, outer and inner.
constexpr int kLipCorners[] = {kRightMouthCorner, kLeftMouthCorner, kInnerRightCorner,
                               kInnerLeftCorner};

Shape68 NeutralFace() {
  Shape68 s;
  for (int i = kJawFirst; i <= kJawLast; ++i) {
    const double t = std::numbers::pi * i / 16.0;
    s[i] = {-83.0 * std::cos(t), -10.0 + 130.0 * std::sin(t)};
  }
  for (int i = 0; i < 5; ++i) {
    const double x = -75.0 + 15.0 * i;
    const double arc = 8.0 * std::sin(std::numbers::pi * (i + 0.5) / 5.0);
    s[kRightBrowFirst + i] = {x, -42.0 - arc};
    s[kLeftBrowLast - i] = {-x, -42.0 - arc};
  }
  for (int i = 0; i < 4; ++i) s[kNoseRidgeFirst + i] = {0.0, -20.0 + 20.0 * i};
  const double nostril_x[] = {-18, -9, 0, 9, 18}, nostril_y[] = {50, 53, 55, 53, 50};
  for (int i = 0; i < 5; ++i) s[kLowerNoseFirst + i] = {nostril_x[i], nostril_y[i]};
  const Point2 right_eye[] = {{-50, -15}, {-38, -22}, {-26, -22}, {-14, -15}, {-26, -9}, {-38, -9}};
  for (int i = 0; i < 6; ++i) s[kRightEyeFirst + i] = right_eye[i];
  // The left eye mirrors the right: inner corner, upper lid, outer corner, lower lid.
  const int mirror[] = {3, 2, 1, 0, 5, 4};
  for (int i = 0; i < 6; ++i) {
    const Point2 p = s[kRightEyeFirst + mirror[i]];
    s[kLeftEyeFirst + i] = {-p.x, p.y};
  }
  const Point2 outer[] = {{-35, 80}, {-22, 73}, {-9, 69}, {0, 71}, {9, 69},   {22, 73},
                          {35, 80},  {22, 90},  {10, 95}, {0, 96}, {-10, 95}, {-22, 90}};
  for (int i = 0; i < 12; ++i) s[kOuterLipFirst + i] = outer[i];
  const Point2 inner[] = {{-30, 80}, {-10, 78}, {0, 78.5}, {10, 78},
                          {30, 80},  {10, 82},  {0, 82.5}, {-10, 82}};
  for (int i = 0; i < 8; ++i) s[kInnerLipFirst + i] = inner[i];
  return s;
}

Shape68 Articulate(const TrueArticulation& a) {
  Shape68 s = NeutralFace();
  const auto move = [&](int i, double dx, double dy) { s[i] = s[i] + Point2{dx, dy}; };
  const auto move_range = [&](int first, int last, double dx, double dy) {
    for (int i = first; i <= last; ++i) move(i, dx, dy);
  };
  // Jaw: rotation about the condyles, seen from the front as a drop growing towards the chin.
  for (int i = kJawFirst; i <= kJawLast; ++i)
    move(i, 0.0, a.jaw_drop * std::sin(std::numbers::pi * i / 16.0));
  move_range(kOuterLowerLipFirst, kOuterLowerLipLast, 0.0, 0.9 * a.jaw_drop);
  move_range(kInnerLowerLipFirst, kInnerLowerLipLast, 0.0, 0.85 * a.jaw_drop);
  for (int i : kLipCorners) move(i, 0.0, 0.45 * a.jaw_drop);
  // Rounding: the lips gather towards the midline and open a little vertically.
  for (int i = kOuterLipFirst; i <= kInnerLipLast; ++i) {
    const double up = s[i].y < 80.0 ? -1.0 : (s[i].y > 80.0 ? 1.0 : 0.0);
    const double outer = i < kInnerLipFirst ? 0.3 : 0.1;
    move(i, -a.rounding * s[i].x / 35.0, outer * up * a.rounding);
  }
  move_range(kInnerLowerLipFirst, kInnerLowerLipLast, 0.0, -a.lower_lip_raise);
  move_range(kOuterLowerLipFirst, kOuterLowerLipLast, 0.0, -0.7 * a.lower_lip_raise);
  for (int i : kLipCorners) move(i, 0.0, -0.3 * a.lower_lip_raise);
  move_range(kOuterUpperLipFirst, kOuterUpperLipLast, 0.0, -a.upper_lip_raise);
  move_range(kInnerUpperLipFirst, kInnerUpperLipLast, 0.0, -0.8 * a.upper_lip_raise);
  for (int i : kLipCorners) move(i, 0.0, -0.3 * a.upper_lip_raise);
  move_range(kLowerNoseFirst, kLowerNoseLast, 0.0, -0.15 * a.upper_lip_raise);
  move_range(kRightBrowFirst, kLeftBrowLast, 0.0, -a.brow_raise);
  // The upper lids (each eye's second and third points) follow the brows a little.
  for (int eye : {kRightEyeFirst, kLeftEyeFirst})
    move_range(eye + 1, eye + 2, 0.0, -0.1 * a.brow_raise);
  return s;
}

double PointDepth(int i) {
  if (i <= kJawLast) {  // the jaw line: behind the eyes at the ears, in front at the chin
    const double t = std::sin(std::numbers::pi * i / 16.0);
    return 60.0 - 80.0 * t;
  }
  if (i <= kLeftBrowLast) return -12.0;                                // brows
  if (i <= kNoseRidgeLast) return -10.0 - 29.0 * (i - kNasion) / 3.0;  // down to the tip at -39
  if (i <= kLowerNoseLast) return -22.0;                               // nostrils
  if (i == kRightEyeOuterCorner || i == kLeftEyeOuterCorner) return 0.0;
  if (i <= kLeftEyeLast) return -6.0;  // the rest of the eyes
  for (int corner : kLipCorners)
    if (i == corner) return -20.0;
  return -28.0;  // lips
}

namespace {

// A smooth zero-mean track: three sinusoids of random frequency (0.3-3 Hz at 25 fps) and phase.
struct Track {
  double amplitude[3], frequency[3], phase[3];
  double operator()(int frame) const {
    double v = 0.0;
    for (int k = 0; k < 3; ++k)
      v += amplitude[k] * std::sin(2.0 * std::numbers::pi * frequency[k] * frame / 25.0 + phase[k]);
    return v;
  }
};

Track RandomTrack(std::mt19937& rng, double sd) {
  std::uniform_real_distribution<double> frequency(0.3, 3.0), phase(0.0, 2.0 * std::numbers::pi);
  Track t{};
  // Three sinusoids of amplitude A have SD A * sqrt(3/2).
  const double a = sd / std::sqrt(1.5);
  for (int k = 0; k < 3; ++k) {
    t.amplitude[k] = a;
    t.frequency[k] = frequency(rng);
    t.phase[k] = phase(rng);
  }
  return t;
}

}  // namespace

std::vector<SyntheticFrame> SyntheticSequence(const SyntheticOptions& options) {
  std::mt19937 rng(options.seed);
  const Track jaw = RandomTrack(rng, 6.0), round = RandomTrack(rng, 3.0),
              lower = RandomTrack(rng, 2.0), upper = RandomTrack(rng, 1.6),
              brow = RandomTrack(rng, 2.0);
  const Track scale = RandomTrack(rng, 0.25), roll = RandomTrack(rng, 0.07),
              tx = RandomTrack(rng, 30.0), ty = RandomTrack(rng, 20.0);
  const Track yaw = RandomTrack(rng, options.rotation_sd),
              pitch = RandomTrack(rng, options.rotation_sd);
  std::normal_distribution<double> noise(0.0, options.noise_px);
  std::vector<SyntheticFrame> frames(static_cast<std::size_t>(options.frames));
  for (int f = 0; f < options.frames; ++f) {
    SyntheticFrame& frame = frames[static_cast<std::size_t>(f)];
    // Jaw drop only opens (a closed jaw cannot close further): shift the track up.
    frame.truth = {std::abs(jaw(f)), round(f), lower(f), upper(f), brow(f)};
    if (options.rigid_motion)
      frame.head_to_image = {2.0 + scale(f), roll(f), 320.0 + tx(f), 240.0 + ty(f)};
    else
      frame.head_to_image = {2.0, 0.0, 320.0, 240.0};
    frame.yaw = yaw(f);
    frame.pitch = pitch(f);
    const Shape68 head = Articulate(frame.truth);
    const double cy = std::cos(frame.yaw), sy = std::sin(frame.yaw);
    const double cp = std::cos(frame.pitch), sp = std::sin(frame.pitch);
    for (int i = 0; i < kLandmarkCount; ++i) {
      // Rotate about the head's vertical axis, then about its horizontal axis (camera axes x
      // right, y down, z forward), and project orthographically.
      const double x = head[i].x, y = head[i].y, z = PointDepth(i);
      const double x1 = cy * x + sy * z, z1 = -sy * x + cy * z;
      const double y2 = cp * y - sp * z1;
      const Point2 p = frame.head_to_image.Apply({x1, y2});
      frame.observed[i] = {p.x + noise(rng), p.y + noise(rng)};
    }
  }
  return frames;
}

Parameters TrueSigns(const TrueArticulation& a) {
  return {a.jaw_drop, a.rounding, a.lower_lip_raise, a.upper_lip_raise, a.brow_raise};
}

std::vector<Shape68> Observed(const std::vector<SyntheticFrame>& frames) {
  std::vector<Shape68> shapes;
  for (const SyntheticFrame& f : frames) shapes.push_back(f.observed);
  return shapes;
}

}  // namespace avp::articulatory::testing
