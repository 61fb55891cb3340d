#include "avpuppet/avatar/landmark_retarget.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/core/statistics.h"

namespace avp::avatar {
namespace {

// The avatar's landmarks as last posed, seen from the front in head units about the rest's outer
// eye corners: x = asset X (the subject's left is the image's right), y = -asset Y.
Shape68 FrontView(const GltfAvatar& avatar, double scale, const gltf::Vec3& origin) {
  Shape68 s;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const gltf::Vec3 p = *avatar.Landmark(i);
    s[i] = {(p.x - origin.x) * scale, -(p.y - origin.y) * scale};
  }
  return s;
}

}  // namespace

std::optional<AvatarLandmarkBasis> AvatarLandmarkBasis::Measure(GltfAvatar& avatar) {
  if (!avatar.has_landmarks()) return std::nullopt;
  const gltf::Vec3 l = *avatar.RestLandmark(landmark::kRightEyeOuterCorner);
  const gltf::Vec3 r = *avatar.RestLandmark(landmark::kLeftEyeOuterCorner);
  const double eyes = std::hypot(r.x - l.x, r.y - l.y);
  if (!(eyes > 0)) return std::nullopt;
  const double scale = 100.0 / eyes;
  const gltf::Vec3 origin{(l.x + r.x) / 2, (l.y + r.y) / 2, (l.z + r.z) / 2};
  AvatarLandmarkBasis basis;
  avatar.Pose(FaceState{});
  basis.rest = FrontView(avatar, scale, origin);
  for (const Blendshape b : kRetargetBlendshapes) {
    FaceState alone;
    alone[b] = 1.0;
    avatar.Pose(alone);
    const Shape68 moved = FrontView(avatar, scale, origin);
    Shape68 d;
    double largest = 0.0;
    for (int i = 0; i < kLandmarkCount; ++i) {
      d[i] = {moved[i].x - basis.rest[i].x, moved[i].y - basis.rest[i].y};
      largest = std::max(largest, std::hypot(d[i].x, d[i].y));
    }
    if (largest < 0.05) continue;  // moves no landmark (no target, or only the eyes')
    basis.blendshapes.push_back(b);
    basis.displacement.push_back(d);
  }
  avatar.Pose(FaceState{});
  if (basis.blendshapes.empty()) return std::nullopt;
  return basis;
}

LandmarkRetarget::LandmarkRetarget(AvatarLandmarkBasis basis, const RetargetOptions& options)
    : basis_(std::move(basis)), options_(options), point_weight_(kLandmarkCount, 0.0) {
  if (basis_.blendshapes.size() != basis_.displacement.size() || basis_.blendshapes.empty())
    throw std::invalid_argument("landmark retargeting needs one displacement per blendshape");
  for (int i = landmark::kOuterLipFirst; i <= landmark::kOuterLipLast; ++i)
    point_weight_[std::size_t(i)] = options_.lip_weight;
  for (int i = landmark::kInnerLipFirst; i <= landmark::kInnerLipLast; ++i)
    point_weight_[std::size_t(i)] = options_.inner_lip_weight;
  for (int i = 4; i <= 12; ++i) point_weight_[std::size_t(i)] = options_.jaw_weight;
  for (int i = landmark::kRightBrowFirst; i <= landmark::kLeftBrowLast; ++i)
    point_weight_[std::size_t(i)] = options_.brow_weight;
  const std::size_t n = basis_.blendshapes.size();
  gram_.assign(n * n, 0.0);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      double g = 0;
      for (int i = 0; i < kLandmarkCount; ++i)
        g += point_weight_[std::size_t(i)] *
             (basis_.displacement[a][i].x * basis_.displacement[b][i].x +
              basis_.displacement[a][i].y * basis_.displacement[b][i].y);
      gram_[a * n + b] = g + (a == b ? options_.ridge : 0.0);
    }
  for (std::size_t k = 0; k < n; ++k) {
    if (basis_.blendshapes[k] == Blendshape::kJawOpen) jaw_open_ = int(k);
    if (basis_.blendshapes[k] == Blendshape::kMouthClose) mouth_close_ = int(k);
  }
}

void LandmarkRetarget::Solve(const Shape68& displacement, const FaceState& start,
                             FaceState& state) const {
  const std::size_t n = basis_.blendshapes.size();
  std::vector<double> rhs(n, 0.0), w(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    double g = 0;
    for (int i = 0; i < kLandmarkCount; ++i)
      g += point_weight_[std::size_t(i)] * (basis_.displacement[k][i].x * displacement[i].x +
                                            basis_.displacement[k][i].y * displacement[i].y);
    rhs[k] = g;
    w[k] = std::clamp(start[basis_.blendshapes[k]], 0.0, 1.0);
  }
  if (jaw_open_ >= 0 && mouth_close_ >= 0)
    w[std::size_t(mouth_close_)] =
        std::min(w[std::size_t(mouth_close_)], w[std::size_t(jaw_open_)]);
  // Cyclic coordinate descent on 1/2 w'Gw - rhs'w over the box (and mouthClose <= jawOpen).
  for (int sweep = 0; sweep < options_.sweeps; ++sweep) {
    double change = 0;
    for (std::size_t k = 0; k < n; ++k) {
      double g = rhs[k];
      for (std::size_t j = 0; j < n; ++j)
        if (j != k) g -= gram_[k * n + j] * w[j];
      double lo = 0.0, hi = 1.0;
      if (int(k) == mouth_close_ && jaw_open_ >= 0) hi = w[std::size_t(jaw_open_)];
      if (int(k) == jaw_open_ && mouth_close_ >= 0) lo = w[std::size_t(mouth_close_)];
      const double next = std::clamp(g / gram_[k * n + k], lo, hi);
      change = std::max(change, std::abs(next - w[k]));
      w[k] = next;
    }
    if (change < 1e-4) break;
  }
  for (std::size_t k = 0; k < n; ++k) state[basis_.blendshapes[k]] = w[k];
}

Shape68 LandmarkRetarget::Landmarks(const FaceState& state) const {
  Shape68 s = basis_.rest;
  for (std::size_t k = 0; k < basis_.blendshapes.size(); ++k) {
    const double w = state[basis_.blendshapes[k]];
    for (int i = 0; i < kLandmarkCount; ++i) {
      s[i].x += w * basis_.displacement[k][i].x;
      s[i].y += w * basis_.displacement[k][i].y;
    }
  }
  return s;
}

std::optional<SpeakerLandmarks> SpeakerLandmarks::FromTrack(
    const std::vector<articulatory::ParamsRecord>& track, const std::vector<bool>& closed) {
  constexpr int n = articulatory::kParameterCount + 1;
  constexpr int m = 2 * kLandmarkCount;
  Eigen::Matrix<double, n, n> ata = Eigen::Matrix<double, n, n>::Zero();
  Eigen::Matrix<double, n, m> atb = Eigen::Matrix<double, n, m>::Zero();
  std::array<std::vector<double>, m> rest_values;
  int rows = 0;
  for (std::size_t f = 0; f < track.size(); ++f) {
    const articulatory::ParamsRecord& r = track[f];
    if (!r.success || !r.has_landmarks) continue;
    const Shape68 head = articulatory::ToHeadFrame(r.landmarks, r.head_to_image);
    Eigen::Matrix<double, m, 1> y;
    for (int i = 0; i < kLandmarkCount; ++i) y[2 * i] = head[i].x, y[2 * i + 1] = head[i].y;
    Eigen::Matrix<double, n, 1> x;
    x[0] = 1.0;
    for (int k = 0; k < articulatory::kParameterCount; ++k) x[k + 1] = r.parameters[k];
    ata += x * x.transpose();
    atb += x * y.transpose();
    ++rows;
    if (f < closed.size() && closed[f])
      for (int c = 0; c < m; ++c) rest_values[std::size_t(c)].push_back(y[c]);
  }
  if (rows < 20 || rest_values[0].empty()) return std::nullopt;
  ata.diagonal().array() += 1e-6;
  const Eigen::Matrix<double, n, m> c = ata.ldlt().solve(atb);
  SpeakerLandmarks out;
  out.loadings_ = c.bottomRows(articulatory::kParameterCount).transpose();
  for (int i = 0; i < kLandmarkCount; ++i)
    out.rest_[i] = {Median(rest_values[std::size_t(2 * i)]),
                    Median(rest_values[std::size_t(2 * i + 1)])};
  return out;
}

std::optional<Shape68> SpeakerLandmarks::Displacement(const articulatory::ParamsRecord& record,
                                                      const articulatory::Parameters& p) const {
  if (!record.success || !record.has_landmarks) return std::nullopt;
  const Shape68 head = articulatory::ToHeadFrame(record.landmarks, record.head_to_image);
  Eigen::Matrix<double, articulatory::kParameterCount, 1> change;
  for (int k = 0; k < articulatory::kParameterCount; ++k) change[k] = p[k] - record.parameters[k];
  const Eigen::Matrix<double, 2 * kLandmarkCount, 1> moved = loadings_ * change;
  Shape68 d;
  for (int i = 0; i < kLandmarkCount; ++i)
    d[i] = {head[i].x + moved[2 * i] - rest_[i].x, head[i].y + moved[2 * i + 1] - rest_[i].y};
  return d;
}

}  // namespace avp::avatar
