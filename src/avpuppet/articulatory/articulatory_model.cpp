#include "avpuppet/articulatory/articulatory_model.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "avpuppet/core/statistics.h"
#include "avpuppet/core/utc_time.h"

namespace avp::articulatory {
namespace {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

// The points of first..last ranges, in order; N is their total count.
template <std::size_t N>
constexpr std::array<int, N> PointRanges(std::initializer_list<std::array<int, 2>> ranges) {
  std::array<int, N> out{};
  std::size_t k = 0;
  for (const auto& [first, last] : ranges)
    for (int i = first; i <= last; ++i) out[k++] = i;
  return out;
}

using namespace landmark;
// The lower jaw, four points either side of the chin.
constexpr auto kJawPoints = PointRanges<9>({{kChin - 4, kChin + 4}});
constexpr auto kLipPoints = PointRanges<20>({{kOuterLipFirst, kInnerLipLast}});
constexpr auto kLowerLipPoints = PointRanges<8>(
    {{kOuterLowerLipFirst, kOuterLowerLipLast}, {kInnerLowerLipFirst, kInnerLowerLipLast}});
constexpr auto kUpperLipPoints = PointRanges<8>(
    {{kOuterUpperLipFirst, kOuterUpperLipLast}, {kInnerUpperLipFirst, kInnerUpperLipLast}});
constexpr auto kBrowPoints = PointRanges<10>({{kRightBrowFirst, kLeftBrowLast}});
// The middle of the outer upper lip.
constexpr auto kUpperLipMiddlePoints = PointRanges<3>({{kUpperLipTop - 1, kUpperLipTop + 1}});

int X(int point) { return 2 * point; }
int Y(int point) { return 2 * point + 1; }

double MeanY(const Vector& v, std::span<const int> points) {
  double sum = 0.0;
  for (int p : points) sum += v[Y(p)];
  return sum / static_cast<double>(points.size());
}

double InnerOpening(const Vector& v) {
  double sum = 0.0;  // summed in the order the figures were first computed in
  for (const auto& [upper, lower] : kInnerLipPairs) sum = sum + v[Y(lower)] - v[Y(upper)];
  return sum / double(kInnerLipPairs.size());
}

// The geometric reading of a loading that must be positive for the parameter's named direction.
double SignTest(Parameter parameter, const Vector& loading) {
  switch (parameter) {
    case kJaw1:  // the chin goes down
      return loading[Y(kChin)];
    case kLips1:  // the mouth narrows
      return -(loading[X(kLeftMouthCorner)] - loading[X(kRightMouthCorner)]);
    case kLips2:  // the inner lips come together
      return -InnerOpening(loading);
    case kLips3:  // the upper lip goes up
      return -MeanY(loading, kUpperLipMiddlePoints);
    case kEyebrow:  // the brows go up
      return -MeanY(loading, kBrowPoints);
  }
  return 0.0;
}

Vector ToVector(const Shape68& shape) {
  Vector v(kCoordinateCount);
  for (int i = 0; i < kLandmarkCount; ++i) {
    v[X(i)] = shape[i].x;
    v[Y(i)] = shape[i].y;
  }
  return v;
}

Shape68 ToShape(const Vector& v) {
  Shape68 shape;
  for (int i = 0; i < kLandmarkCount; ++i) shape[i] = {v[X(i)], v[Y(i)]};
  return shape;
}

// Centres the reference at the origin, turns the outer eye corner line horizontal and scales it
// to kHeadCanthalWidth.
void NormaliseReference(std::array<Point2, kStablePoints.size()>& ref) {
  Point2 mean;
  for (const Point2& p : ref) mean = mean + p;
  mean = (1.0 / static_cast<double>(ref.size())) * mean;
  const Point2 eye_line = ref[3] - ref[0];  // kStablePoints[0], [3]: the outer eye corners
  const double length = std::hypot(eye_line.x, eye_line.y);
  if (!(length > 0.0)) throw std::invalid_argument("the eye corners of the mean shape coincide");
  const double angle = std::atan2(eye_line.y, eye_line.x);
  const double c = std::cos(-angle) * kHeadCanthalWidth / length;
  const double s = std::sin(-angle) * kHeadCanthalWidth / length;
  for (Point2& p : ref) {
    const Point2 d = p - mean;
    p = {c * d.x - s * d.y, s * d.x + c * d.y};
  }
}

// Shapes in the head frame, one row each: generalised Procrustes on the stable points.
Matrix AlignToHeadFrame(std::span<const Shape68> shapes) {
  const int n = static_cast<int>(shapes.size());
  auto ref = Gather(shapes[0], kStablePoints);
  NormaliseReference(ref);
  for (int iteration = 0; iteration < 5; ++iteration) {
    std::array<Point2, kStablePoints.size()> sum{};
    for (int i = 0; i < n; ++i) {
      const auto stable = Gather(shapes[i], kStablePoints);
      const Similarity2 head_to_image = FitSimilarity(ref, stable);
      for (std::size_t k = 0; k < stable.size(); ++k)
        sum[k] = sum[k] + head_to_image.Invert(stable[k]);
    }
    for (Point2& p : sum) p = (1.0 / n) * p;
    NormaliseReference(sum);
    ref = sum;
  }
  Matrix aligned(n, kCoordinateCount);
  for (int i = 0; i < n; ++i) {
    const Similarity2 head_to_image = FitSimilarity(ref, Gather(shapes[i], kStablePoints));
    aligned.row(i) = ToVector(ToHeadFrame(shapes[i], head_to_image)).transpose();
  }
  return aligned;
}

// Per frame, the RMS over all coordinates of a robust z-score: the distance from the median in
// units of the 10-90 % quantile range / 2.563 (the SD of a normal sample). The wide quantile
// range, not the MAD, because a talker's coordinates are bimodal (rest and speech): in a short
// clip that is mostly rest, the MAD would make every wide opening look like an outlier.
Vector RobustFrameScores(const Matrix& aligned) {
  const Eigen::Index n = aligned.rows();
  Vector sum = Vector::Zero(n);
  std::vector<double> column(static_cast<std::size_t>(n));
  for (Eigen::Index c = 0; c < aligned.cols(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) column[static_cast<std::size_t>(i)] = aligned(i, c);
    const double median = Median(column);
    const double sd = std::max((Percentile(column, 90) - Percentile(column, 10)) / 2.563, 1e-6);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double z = (aligned(i, c) - median) / sd;
      sum[i] += z * z;
    }
  }
  return (sum / static_cast<double>(aligned.cols())).cwiseSqrt();
}

// One guided-PCA step on the covariance of the residual: the first principal component of
// `columns`, as a unit-variance score; the regression of every coordinate on that score (its
// covariance with them); the sign for which `sign_test(loading)` is positive. The step's part
// is removed from the residual covariance. On a data matrix this is the same as regressing the
// residual rows on the score and subtracting the fit.
template <typename SignTest>
Vector GuidedStep(Matrix& covariance, const std::vector<int>& columns, SignTest sign_test,
                  std::string_view name) {
  const auto k = static_cast<Eigen::Index>(columns.size());
  Matrix subset(k, k);
  for (Eigen::Index i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < k; ++j) subset(i, j) = covariance(columns[i], columns[j]);
  const Eigen::SelfAdjointEigenSolver<Matrix> pca(subset);
  const Vector direction = pca.eigenvectors().col(k - 1);
  const double variance = direction.dot(subset * direction);
  if (!(variance > 1e-18))
    throw std::invalid_argument("the training shapes do not move the " + std::string(name) +
                                " points");
  Vector loading = Vector::Zero(covariance.rows());
  for (Eigen::Index j = 0; j < k; ++j) loading += covariance.col(columns[j]) * direction[j];
  loading /= std::sqrt(variance);
  if (sign_test(loading) < 0.0) loading = -loading;
  covariance -= loading * loading.transpose();
  return loading;
}

std::vector<int> Coordinates(std::span<const int> points, bool x, bool y) {
  std::vector<int> columns;
  for (int p : points) {
    if (x) columns.push_back(X(p));
    if (y) columns.push_back(Y(p));
  }
  return columns;
}

// The nose tip's displacement from the outer eye corners' midpoint that a loading describes.
Point2 NoseTipShift(const Vector& v) {
  return {v[X(30)] - 0.5 * (v[X(36)] + v[X(45)]), v[Y(30)] - 0.5 * (v[Y(36)] + v[Y(45)])};
}

ArticulatoryModel GuidedPca(const ShapeStatistics& statistics, int residual_components) {
  ArticulatoryModel model;
  model.mean = statistics.mean;
  Matrix residual = statistics.covariance;
  const double total = residual.trace();
  if (!(total > 0.0)) throw std::invalid_argument("the training shapes do not move");
  model.variance.total_variance = total;

  // Out-of-plane head rotation first: a turn moves the nose ridge sideways against the eyes, a
  // nod moves it up and down. Speech moves neither, so removing them first keeps yaw out of
  // the lip parameters and pitch out of jaw1.
  const std::span<const int> ridge = kNoseRidgePoints;
  model.rotation_loadings.resize(kCoordinateCount, kRotationCount);
  model.rotation_loadings.col(kYaw) = GuidedStep(
      residual, Coordinates(ridge, true, false), [](const Vector& l) { return NoseTipShift(l).x; },
      "nose (yaw)");
  model.rotation_loadings.col(kPitch) = GuidedStep(
      residual, Coordinates(ridge, false, true), [](const Vector& l) { return NoseTipShift(l).y; },
      "nose (pitch)");
  for (int r = 0; r < kRotationCount; ++r)
    model.variance.rotation_share[r] = model.rotation_loadings.col(r).squaredNorm() / total;

  model.loadings.resize(kCoordinateCount, kParameterCount);
  for (int k = 0; k < kParameterCount; ++k) {
    const auto parameter = static_cast<Parameter>(k);
    model.loadings.col(k) = GuidedStep(
        residual, Coordinates(ParameterPoints(parameter), true, true),
        [parameter](const Vector& l) { return SignTest(parameter, l); }, kParameterNames[k]);
    model.variance.share[k] = model.loadings.col(k).squaredNorm() / total;
  }
  model.variance.residual_share = residual.trace() / total;

  const Eigen::SelfAdjointEigenSolver<Matrix> rest(residual);
  const Vector eigenvalues = rest.eigenvalues().reverse().cwiseMax(0.0);
  const double rest_total = eigenvalues.sum();
  for (int k = 0; k < residual_components && k < eigenvalues.size() && rest_total > 0.0; ++k)
    model.variance.residual_components.push_back(eigenvalues[k] / rest_total);

  model.provenance.frames = statistics.frames;
  model.provenance.frames_rejected = statistics.frames_rejected;
  return model;
}

}  // namespace

std::span<const int> ParameterPoints(Parameter parameter) {
  switch (parameter) {
    case kJaw1:
      return kJawPoints;
    case kLips1:
      return kLipPoints;
    case kLips2:
      return kLowerLipPoints;
    case kLips3:
      return kUpperLipPoints;
    case kEyebrow:
      return kBrowPoints;
  }
  return {};
}

Shape68 ArticulatoryModel::MeanShape() const { return ToShape(mean); }

Shape68 ArticulatoryModel::Reconstruct(const Parameters& parameters) const {
  const Eigen::Map<const Eigen::Matrix<double, kParameterCount, 1>> p(parameters.data());
  return ToShape(mean + loadings * p);
}

Shape68 ArticulatoryModel::Reconstruct(const Parameters& parameters, const Rotation& rotation,
                                       const Similarity2& head_to_image) const {
  const Eigen::Map<const Eigen::Matrix<double, kParameterCount, 1>> p(parameters.data());
  const Eigen::Map<const Eigen::Matrix<double, kRotationCount, 1>> r(rotation.data());
  Shape68 shape = ToShape(mean + loadings * p + rotation_loadings * r);
  for (Point2& point : shape.points) point = head_to_image.Apply(point);
  return shape;
}

double ArticulatoryModel::MeanInnerLipOpening() const { return InnerOpening(mean); }

Parameters ArticulatoryModel::InnerLipOpeningGradient() const {
  Parameters gradient{};
  for (int k = 0; k < kParameterCount; ++k) gradient[k] = InnerOpening(loadings.col(k));
  return gradient;
}

std::pair<double, double> ArticulatoryModel::RotationAngles(const Rotation& rotation) const {
  const Eigen::Map<const Eigen::Matrix<double, kRotationCount, 1>> r(rotation.data());
  const Point2 tip = NoseTipShift(rotation_loadings * r);
  const double depth = kNoseTipDepth;
  const auto angle = [depth](double shift) {
    return std::asin(std::clamp(shift / depth, -1.0, 1.0));
  };
  // Camera axes (x right, y down, z forward), the nose tip in front of the eyes: a nod down
  // (positive Rx) moves it down, a turn with positive Ry moves it left.
  return {angle(tip.y), angle(-tip.x)};
}

ShapeStatistics HeadFrameStatistics(std::span<const Shape68> shapes, double outlier_z,
                                    int min_frames) {
  if (static_cast<int>(shapes.size()) < std::max(min_frames, 2))
    throw std::invalid_argument("an articulatory model needs at least " +
                                std::to_string(std::max(min_frames, 2)) +
                                " frames with a face, got " + std::to_string(shapes.size()));
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (const Point2& p : shapes[i].points)
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        throw std::invalid_argument("training shape " + std::to_string(i) +
                                    " has a non-finite point");

  Matrix aligned = AlignToHeadFrame(shapes);
  int rejected = 0;
  if (outlier_z > 0.0) {
    const Vector scores = RobustFrameScores(aligned);
    std::vector<Shape68> kept;
    kept.reserve(shapes.size());
    for (std::size_t i = 0; i < shapes.size(); ++i)
      if (scores[static_cast<Eigen::Index>(i)] <= outlier_z) kept.push_back(shapes[i]);
    rejected = static_cast<int>(shapes.size() - kept.size());
    if (rejected > 0 && static_cast<int>(kept.size()) >= std::max(min_frames, 2))
      aligned = AlignToHeadFrame(kept);
    else
      rejected = 0;
  }
  ShapeStatistics statistics;
  statistics.frames = static_cast<int>(aligned.rows());
  statistics.frames_rejected = rejected;
  statistics.mean = aligned.colwise().mean().transpose();
  const Matrix centred = aligned.rowwise() - statistics.mean.transpose();
  statistics.covariance = centred.transpose() * centred / static_cast<double>(statistics.frames);
  return statistics;
}

ArticulatoryModel ModelFromStatistics(const ShapeStatistics& statistics,
                                      const TrainingOptions& options) {
  if (statistics.mean.size() != kCoordinateCount ||
      statistics.covariance.rows() != kCoordinateCount ||
      statistics.covariance.cols() != kCoordinateCount)
    throw std::invalid_argument("shape statistics need " + std::to_string(kCoordinateCount) +
                                " coordinates");
  if (!statistics.mean.allFinite() || !statistics.covariance.allFinite())
    throw std::invalid_argument("shape statistics with a non-finite number");
  ArticulatoryModel model = GuidedPca(statistics, options.residual_components);
  model.provenance.speaker = options.speaker;
  model.provenance.inputs = options.inputs;
  model.provenance.created = UtcNow();
  return model;
}

ArticulatoryModel TrainModel(std::span<const Shape68> shapes, const TrainingOptions& options) {
  return ModelFromStatistics(HeadFrameStatistics(shapes, options.outlier_z), options);
}

Shape68 ToHeadFrame(const Shape68& observed, const Similarity2& head_to_image) {
  Shape68 head;
  for (int i = 0; i < kLandmarkCount; ++i) head[i] = head_to_image.Invert(observed[i]);
  return head;
}

double InnerLipOpening(const Shape68& head_shape) { return InnerOpening(ToVector(head_shape)); }

ArticulatoryFit FitShape(const ArticulatoryModel& model, const Shape68& observed,
                         const FitOptions& options) {
  constexpr int kUnknowns = kRotationCount + kParameterCount;
  using MatrixN = Eigen::Matrix<double, kUnknowns, kUnknowns>;
  using VectorN = Eigen::Matrix<double, kUnknowns, 1>;
  Eigen::Matrix<double, Eigen::Dynamic, kUnknowns> basis(kCoordinateCount, kUnknowns);
  basis << model.rotation_loadings, model.loadings;
  MatrixN normal = basis.transpose() * basis;
  // The prior and the bound are on the articulatory parameters; head rotation is free.
  normal.diagonal().tail<kParameterCount>().array() += options.prior_weight;
  const Eigen::LDLT<MatrixN> unconstrained(normal);
  const bool bounded = options.bound > 0.0;
  VectorN lower = VectorN::Constant(-std::numeric_limits<double>::infinity());
  VectorN upper = VectorN::Constant(std::numeric_limits<double>::infinity());
  if (bounded) {
    lower.tail<kParameterCount>().setConstant(-options.bound);
    upper.tail<kParameterCount>().setConstant(options.bound);
  }

  ArticulatoryFit fit;
  VectorN p = VectorN::Zero();
  const auto stable_observed = Gather(observed, kStablePoints);
  Vector head;
  const int iterations = std::max(1, options.iterations);
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const Shape68 model_shape = ToShape(model.mean + basis * p);
    fit.head_to_image = FitSimilarity(Gather(model_shape, kStablePoints), stable_observed);
    head = ToVector(ToHeadFrame(observed, fit.head_to_image));
    const VectorN rhs = basis.transpose() * (head - model.mean);
    p = unconstrained.solve(rhs);
    if ((p.array() < lower.array()).any() || (p.array() > upper.array()).any()) {
      // Box-constrained least squares by cyclic coordinate descent: a convex quadratic in
      // seven variables, so this converges to the exact constrained optimum.
      p = p.cwiseMax(lower).cwiseMin(upper);
      for (int sweep = 0; sweep < 500; ++sweep) {
        double change = 0.0;
        for (int j = 0; j < kUnknowns; ++j) {
          const double others = normal.row(j).dot(p) - normal(j, j) * p[j];
          const double value = std::clamp((rhs[j] - others) / normal(j, j), lower[j], upper[j]);
          change = std::max(change, std::abs(value - p[j]));
          p[j] = value;
        }
        if (change < 1e-12) break;
      }
    }
  }
  for (int r = 0; r < kRotationCount; ++r) fit.rotation[r] = p[r];
  for (int k = 0; k < kParameterCount; ++k) fit.parameters[k] = p[kRotationCount + k];
  fit.clamped = bounded && p.tail<kParameterCount>().cwiseAbs().maxCoeff() >= options.bound - 1e-12;
  fit.rms_error = std::sqrt((head - model.mean - basis * p).squaredNorm() / kLandmarkCount);
  return fit;
}

}  // namespace avp::articulatory
