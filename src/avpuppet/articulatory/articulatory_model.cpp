#include "avpuppet/articulatory/articulatory_model.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

namespace avp::articulatory {
namespace {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

constexpr int kJawPoints[] = {4, 5, 6, 7, 8, 9, 10, 11, 12};
constexpr int kLipPoints[] = {48, 49, 50, 51, 52, 53, 54, 55, 56, 57,
                              58, 59, 60, 61, 62, 63, 64, 65, 66, 67};
constexpr int kLowerLipPoints[] = {55, 56, 57, 58, 59, 65, 66, 67};
constexpr int kUpperLipPoints[] = {49, 50, 51, 52, 53, 61, 62, 63};
constexpr int kBrowPoints[] = {17, 18, 19, 20, 21, 22, 23, 24, 25, 26};

int X(int point) { return 2 * point; }
int Y(int point) { return 2 * point + 1; }

double MeanY(const Vector& v, std::initializer_list<int> points) {
  double sum = 0.0;
  for (int p : points) sum += v[Y(p)];
  return sum / static_cast<double>(points.size());
}

double InnerOpening(const Vector& v) {
  return (v[Y(67)] - v[Y(61)] + v[Y(66)] - v[Y(62)] + v[Y(65)] - v[Y(63)]) / 3.0;
}

// The geometric reading of a loading that must be positive for the parameter's named direction.
double SignTest(Parameter parameter, const Vector& loading) {
  switch (parameter) {
    case kJaw1:  // the chin goes down
      return loading[Y(8)];
    case kLips1:  // the mouth narrows
      return -(loading[X(54)] - loading[X(48)]);
    case kLips2:  // the inner lips come together
      return -InnerOpening(loading);
    case kLips3:  // the upper lip goes up
      return -MeanY(loading, {50, 51, 52});
    case kEyebrow:  // the brows go up
      return -MeanY(loading, {17, 18, 19, 20, 21, 22, 23, 24, 25, 26});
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
  const Point2 eye_line = ref[3] - ref[0];  // kStablePoints[0] = 36, [3] = 45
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

std::string NowUtc() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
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

double Median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Per frame, the RMS over all coordinates of the robust z-score (distance from the median in
// units of 1.4826 MAD, the SD of a normal sample).
Vector RobustFrameScores(const Matrix& aligned) {
  const Eigen::Index n = aligned.rows();
  Vector sum = Vector::Zero(n);
  std::vector<double> column(static_cast<std::size_t>(n));
  for (Eigen::Index c = 0; c < aligned.cols(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) column[static_cast<std::size_t>(i)] = aligned(i, c);
    const double median = Median(column);
    for (double& v : column) v = std::abs(v - median);
    const double sd = std::max(1.4826 * Median(column), 1e-6);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double z = (aligned(i, c) - median) / sd;
      sum[i] += z * z;
    }
  }
  return (sum / static_cast<double>(aligned.cols())).cwiseSqrt();
}

ArticulatoryModel GuidedPca(const Matrix& aligned, int residual_components) {
  const int n = static_cast<int>(aligned.rows());
  ArticulatoryModel model;
  model.mean = aligned.colwise().mean().transpose();
  Matrix residual = aligned.rowwise() - model.mean.transpose();
  const double total = residual.squaredNorm();
  if (!(total > 0.0)) throw std::invalid_argument("the training shapes do not move");
  model.variance.total_variance = total / n;
  model.loadings.resize(kCoordinateCount, kParameterCount);

  for (int k = 0; k < kParameterCount; ++k) {
    const auto parameter = static_cast<Parameter>(k);
    const std::span<const int> points = ParameterPoints(parameter);
    Matrix subset(n, 2 * static_cast<int>(points.size()));
    for (std::size_t j = 0; j < points.size(); ++j) {
      subset.col(2 * static_cast<int>(j)) = residual.col(X(points[j]));
      subset.col(2 * static_cast<int>(j) + 1) = residual.col(Y(points[j]));
    }
    const Eigen::SelfAdjointEigenSolver<Matrix> pca(subset.transpose() * subset);
    const Vector direction = pca.eigenvectors().col(pca.eigenvectors().cols() - 1);
    Vector score = subset * direction;
    const double sd = std::sqrt(score.squaredNorm() / n);
    if (!(sd > 1e-9))
      throw std::invalid_argument("the training shapes do not move the " +
                                  std::string(kParameterNames[k]) + " points");
    score /= sd;
    Vector loading = residual.transpose() * score / n;
    if (SignTest(parameter, loading) < 0.0) {
      loading = -loading;
      score = -score;
    }
    residual -= score * loading.transpose();
    model.loadings.col(k) = loading;
    model.variance.share[k] = n * loading.squaredNorm() / total;
  }
  model.variance.residual_share = residual.squaredNorm() / total;

  const Eigen::SelfAdjointEigenSolver<Matrix> rest(residual.transpose() * residual);
  const Vector eigenvalues = rest.eigenvalues().reverse();
  const double rest_total = eigenvalues.sum();
  for (int k = 0; k < residual_components && k < eigenvalues.size() && rest_total > 0.0; ++k)
    model.variance.residual_components.push_back(eigenvalues[k] / rest_total);

  model.provenance.frames = n;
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

Shape68 ArticulatoryModel::Reconstruct(const Parameters& parameters,
                                       const Similarity2& head_to_image) const {
  Shape68 shape = Reconstruct(parameters);
  for (Point2& p : shape.points) p = head_to_image.Apply(p);
  return shape;
}

double ArticulatoryModel::MeanInnerLipOpening() const { return InnerOpening(mean); }

Parameters ArticulatoryModel::InnerLipOpeningGradient() const {
  Parameters gradient{};
  for (int k = 0; k < kParameterCount; ++k) gradient[k] = InnerOpening(loadings.col(k));
  return gradient;
}

ArticulatoryModel TrainModel(std::span<const Shape68> shapes, const TrainingOptions& options) {
  if (static_cast<int>(shapes.size()) < kMinTrainingFrames)
    throw std::invalid_argument("an articulatory model needs at least " +
                                std::to_string(kMinTrainingFrames) + " frames with a face, got " +
                                std::to_string(shapes.size()));
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (const Point2& p : shapes[i].points)
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        throw std::invalid_argument("training shape " + std::to_string(i) +
                                    " has a non-finite point");

  Matrix aligned = AlignToHeadFrame(shapes);
  int rejected = 0;
  if (options.outlier_z > 0.0) {
    const Vector scores = RobustFrameScores(aligned);
    std::vector<Shape68> kept;
    kept.reserve(shapes.size());
    for (std::size_t i = 0; i < shapes.size(); ++i)
      if (scores[static_cast<Eigen::Index>(i)] <= options.outlier_z) kept.push_back(shapes[i]);
    rejected = static_cast<int>(shapes.size() - kept.size());
    if (rejected > 0 && static_cast<int>(kept.size()) >= kMinTrainingFrames)
      aligned = AlignToHeadFrame(kept);
    else
      rejected = 0;
  }
  ArticulatoryModel model = GuidedPca(aligned, options.residual_components);
  model.provenance.speaker = options.speaker;
  model.provenance.inputs = options.inputs;
  model.provenance.frames_rejected = rejected;
  model.provenance.created = NowUtc();
  return model;
}

Shape68 ToHeadFrame(const Shape68& observed, const Similarity2& head_to_image) {
  Shape68 head;
  for (int i = 0; i < kLandmarkCount; ++i) head[i] = head_to_image.Invert(observed[i]);
  return head;
}

double InnerLipOpening(const Shape68& head_shape) { return InnerOpening(ToVector(head_shape)); }

ArticulatoryFit FitShape(const ArticulatoryModel& model, const Shape68& observed,
                         const FitOptions& options) {
  using Matrix5 = Eigen::Matrix<double, kParameterCount, kParameterCount>;
  using Vector5 = Eigen::Matrix<double, kParameterCount, 1>;
  const auto& L = model.loadings;
  Matrix5 normal = L.transpose() * L;
  normal.diagonal().array() += options.prior_weight;
  const Eigen::LDLT<Matrix5> unconstrained(normal);
  const bool bounded = options.bound > 0.0;

  ArticulatoryFit fit;
  Vector5 p = Vector5::Zero();
  const auto stable_observed = Gather(observed, kStablePoints);
  Vector head;
  const int iterations = std::max(1, options.iterations);
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const Shape68 model_shape = ToShape(model.mean + L * p);
    fit.head_to_image = FitSimilarity(Gather(model_shape, kStablePoints), stable_observed);
    head = ToVector(ToHeadFrame(observed, fit.head_to_image));
    const Vector5 rhs = L.transpose() * (head - model.mean);
    p = unconstrained.solve(rhs);
    if (bounded && p.cwiseAbs().maxCoeff() > options.bound) {
      // Box-constrained least squares by cyclic coordinate descent: the problem is a convex
      // quadratic in five variables, so this converges to the exact constrained optimum.
      p = p.cwiseMax(-options.bound).cwiseMin(options.bound);
      for (int sweep = 0; sweep < 200; ++sweep) {
        double change = 0.0;
        for (int j = 0; j < kParameterCount; ++j) {
          const double others = normal.row(j).dot(p) - normal(j, j) * p[j];
          const double value =
              std::clamp((rhs[j] - others) / normal(j, j), -options.bound, options.bound);
          change = std::max(change, std::abs(value - p[j]));
          p[j] = value;
        }
        if (change < 1e-12) break;
      }
    }
  }
  for (int k = 0; k < kParameterCount; ++k) fit.parameters[k] = p[k];
  fit.clamped = bounded && p.cwiseAbs().maxCoeff() >= options.bound - 1e-12;
  fit.rms_error = std::sqrt((head - model.mean - L * p).squaredNorm() / kLandmarkCount);
  return fit;
}

}  // namespace avp::articulatory
