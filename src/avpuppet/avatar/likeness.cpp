#include "avpuppet/avatar/likeness.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

#include "avpuppet/gltf/identity.h"

namespace avp::avatar {

namespace {

using Complex = std::complex<double>;

double PointWeight(int id) {
  if (id >= 60) return 0.0;              // inner lips: the expression's
  if (id >= 17 && id <= 26) return 0.5;  // brows
  return 1.0;                            // jaw line, nose, eyes, outer lips
}

// The front view of an asset point: x to the image's right (+X), y down (-Y), metres.
Complex Front(const gltf::Vec3& p) { return {p.x, -p.y}; }

// The displacement of `vertex` of primitive `p` under identity target `target`, front view.
Complex ModeDelta(const gltf::AvatarAsset& identity, int p, std::uint32_t vertex, int target) {
  const gltf::Primitive& prim = identity.primitives[std::size_t(p)];
  for (const gltf::TargetDeltas& deltas : prim.morphs) {
    if (deltas.target != target) continue;
    const auto it = std::lower_bound(
        deltas.moved.begin(), deltas.moved.end(), vertex,
        [](const gltf::TargetDeltas::MovedVertex& m, std::uint32_t v) { return m.vertex < v; });
    if (it == deltas.moved.end() || it->vertex != vertex) return {};
    return Front(prim.world_from_mesh.TransformDirection(it->position_delta));
  }
  return {};
}

// The weighted similarity (a complex scale-rotation and a shift) taking `from` onto `to`.
std::vector<Complex> Align(const std::vector<Complex>& from, const std::vector<Complex>& to,
                           const std::vector<double>& c) {
  Complex mean_from, mean_to;
  double total = 0;
  for (std::size_t j = 0; j < from.size(); ++j)
    mean_from += c[j] * from[j], mean_to += c[j] * to[j], total += c[j];
  mean_from /= total, mean_to /= total;
  Complex cross;
  double norm = 0;
  for (std::size_t j = 0; j < from.size(); ++j) {
    const Complex f = from[j] - mean_from;
    cross += c[j] * (to[j] - mean_to) * std::conj(f);
    norm += c[j] * std::norm(f);
  }
  const Complex z = norm > 0 ? cross / norm : Complex(1, 0);
  std::vector<Complex> out(from.size());
  for (std::size_t j = 0; j < from.size(); ++j) out[j] = mean_to + z * (from[j] - mean_from);
  return out;
}

double WeightedRmsMm(const std::vector<Complex>& a, const std::vector<Complex>& b,
                     const std::vector<double>& c) {
  double sum = 0, total = 0;
  for (std::size_t j = 0; j < a.size(); ++j) sum += c[j] * std::norm(a[j] - b[j]), total += c[j];
  return 1000.0 * std::sqrt(sum / total);
}

}  // namespace

LikenessFit FitLikeness(const gltf::AvatarAsset& face, const gltf::AvatarAsset& identity,
                        const Shape68& speaker_rest, const LikenessOptions& options) {
  if (face.landmarks68.size() != std::size_t(kLandmarkCount))
    throw std::invalid_argument(face.source.filename().string() +
                                " has no 68 landmark vertices: its likeness cannot be fitted");
  if (const std::string mismatch = gltf::IdentityLayoutMismatch(face, identity); !mismatch.empty())
    throw std::invalid_argument(mismatch);
  const int modes = int(identity.targets.size());
  const std::size_t n = face.landmarks68.size();
  std::vector<Complex> rest(n), speaker(n);
  std::vector<double> c(n);
  Eigen::MatrixXd d(2 * n, modes);  // rows: x then y of each landmark
  for (const gltf::LandmarkVertex& l : face.landmarks68) {
    const std::size_t j = std::size_t(l.id);
    const gltf::Primitive& prim = face.primitives[std::size_t(l.primitive)];
    rest[j] = Front(prim.world_from_mesh.TransformPoint(prim.positions[l.vertex]));
    speaker[j] = {speaker_rest[l.id].x, speaker_rest[l.id].y};
    c[j] = PointWeight(l.id);
    for (int t = 0; t < modes; ++t) {
      const Complex delta = ModeDelta(identity, l.primitive, l.vertex, t);
      d(Eigen::Index(2 * j), t) = delta.real();
      d(Eigen::Index(2 * j + 1), t) = delta.imag();
    }
  }
  if (options.seen_at_rest) {
    // What the tracker saw, brought into the vertices' frame, stands for the rest: the rest plus
    // the tracker's offset from the vertices.
    std::vector<Complex> seen(n);
    for (std::size_t j = 0; j < n; ++j)
      seen[j] = {(*options.seen_at_rest)[int(j)].x, (*options.seen_at_rest)[int(j)].y};
    rest = Align(seen, rest, c);
  }
  Eigen::VectorXd cw(2 * n);
  for (std::size_t j = 0; j < n; ++j) cw(Eigen::Index(2 * j)) = cw(Eigen::Index(2 * j + 1)) = c[j];
  const double noise = options.noise_mm / 1000.0;
  const Eigen::MatrixXd normal =
      d.transpose() * cw.asDiagonal() * d + noise * noise * Eigen::MatrixXd::Identity(modes, modes);
  const Eigen::LDLT<Eigen::MatrixXd> solver(normal);

  LikenessFit fit;
  fit.rms_before_mm = WeightedRmsMm(rest, Align(speaker, rest, c), c);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(modes);
  std::vector<Complex> avatar = rest;
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    const std::vector<Complex> target = Align(speaker, avatar, c);
    Eigen::VectorXd residual(2 * n);
    for (std::size_t j = 0; j < n; ++j) {
      residual(Eigen::Index(2 * j)) = target[j].real() - rest[j].real();
      residual(Eigen::Index(2 * j + 1)) = target[j].imag() - rest[j].imag();
    }
    Eigen::VectorXd next = solver.solve(d.transpose() * cw.asDiagonal() * residual);
    next = next.cwiseMax(-options.limit).cwiseMin(options.limit);
    const double change = (next - w).cwiseAbs().maxCoeff();
    w = next;
    const Eigen::VectorXd moved = d * w;
    for (std::size_t j = 0; j < n; ++j)
      avatar[j] = rest[j] + Complex(moved(Eigen::Index(2 * j)), moved(Eigen::Index(2 * j + 1)));
    if (change < 1e-4) break;
  }
  fit.rms_after_mm = WeightedRmsMm(avatar, Align(speaker, avatar, c), c);
  fit.weights.assign(std::size_t(modes), 0.0f);
  for (int t = 0; t < modes; ++t) fit.weights[std::size_t(t)] = float(w(t));
  return fit;
}

}  // namespace avp::avatar
