#include "avpuppet/appearance/linear_map.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

namespace avp::appearance {

Eigen::VectorXd LinearMap::Apply(const Eigen::VectorXd& x) const {
  if (x.size() != mean.size())
    throw std::invalid_argument("the map takes " + std::to_string(mean.size()) +
                                " coefficients, got " + std::to_string(x.size()));
  return weights * (x - mean).cwiseProduct(scale) + intercept;
}

namespace {

// A ridge regression's work that does not depend on the ridge: the standardised coefficients,
// their Gram matrix (primal when there are fewer coefficients than samples, dual otherwise) and
// the right-hand side. Cross-validation solves it for every candidate ridge of a fold, so the
// Gram matrix, which dominates the cost, is formed once per fold instead of once per ridge.
class RidgeProblem {
 public:
  RidgeProblem(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) : n_(x.rows()) {
    if (n_ < 2 || y.rows() != n_)
      throw std::invalid_argument("a linear map needs at least 2 samples");
    mean_ = x.colwise().mean().transpose();
    const Eigen::MatrixXd centred = x.rowwise() - mean_.transpose();
    const Eigen::VectorXd sd =
        (centred.colwise().squaredNorm() / double(n_)).cwiseSqrt().transpose();
    scale_ = sd.unaryExpr([](double s) { return s > 1e-12 ? 1.0 / s : 0.0; });
    z_ = centred * scale_.asDiagonal();
    y_mean_ = y.colwise().mean();
    const Eigen::MatrixXd yc = y.rowwise() - y_mean_;
    primal_ = x.cols() <= n_;
    if (primal_) {
      gram_ = z_.transpose() * z_;
      rhs_ = z_.transpose() * yc;
    } else {
      gram_ = z_ * z_.transpose();
      rhs_ = yc;
    }
  }

  LinearMap Solve(double ridge) const {
    LinearMap map;
    map.ridge = ridge;
    map.mean = mean_;
    map.scale = scale_;
    const double lambda = std::max(ridge, 1e-12) * double(n_);
    Eigen::MatrixXd gram = gram_;
    gram.diagonal().array() += lambda;
    const Eigen::MatrixXd w =  // p x outputs
        primal_ ? Eigen::MatrixXd(gram.ldlt().solve(rhs_))
                : Eigen::MatrixXd(z_.transpose() * gram.ldlt().solve(rhs_));
    map.weights = w.transpose();
    map.intercept = y_mean_.transpose();
    return map;
  }

 private:
  Eigen::Index n_;
  Eigen::VectorXd mean_, scale_;
  Eigen::MatrixXd z_;
  Eigen::RowVectorXd y_mean_;
  bool primal_ = true;  // with more coefficients than samples the dual form is the smaller system
  Eigen::MatrixXd gram_, rhs_;
};

}  // namespace

LinearMap FitLinearMap(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, double ridge) {
  return RidgeProblem(x, y).Solve(ridge);
}

Eigen::MatrixXd SelectRows(const Eigen::MatrixXd& m, const std::vector<int>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(Eigen::Index(i)) = m.row(rows[i]);
  return out;
}

void CentreByGroup(Eigen::MatrixXd* x, const std::vector<int>& groups) {
  if (static_cast<Eigen::Index>(groups.size()) != x->rows())
    throw std::invalid_argument("one group per sample is needed");
  std::map<int, std::pair<Eigen::RowVectorXd, int>> sums;
  for (Eigen::Index i = 0; i < x->rows(); ++i) {
    auto [it, fresh] =
        sums.try_emplace(groups[std::size_t(i)], Eigen::RowVectorXd::Zero(x->cols()), 0);
    it->second.first += x->row(i);
    ++it->second.second;
  }
  for (Eigen::Index i = 0; i < x->rows(); ++i) {
    const auto& [sum, count] = sums.at(groups[std::size_t(i)]);
    x->row(i) -= sum / double(count);
  }
}

std::vector<int> AssignFolds(int samples, const std::vector<int>& groups,
                             const CrossValidationOptions& options) {
  std::vector<int> folds(static_cast<std::size_t>(samples));
  if (!groups.empty()) {
    if (static_cast<int>(groups.size()) != samples)
      throw std::invalid_argument("one group per sample is needed");
    std::map<int, int> index;
    for (int g : groups) index.emplace(g, 0);
    int k = 0;
    for (auto& [g, i] : index) i = k++;
    for (int s = 0; s < samples; ++s) folds[std::size_t(s)] = index[groups[std::size_t(s)]];
    return folds;
  }
  std::vector<int> order(static_cast<std::size_t>(samples));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(options.seed);
  std::shuffle(order.begin(), order.end(), rng);
  const int k = std::max(2, std::min(options.folds, samples));
  for (int i = 0; i < samples; ++i) folds[std::size_t(order[std::size_t(i)])] = i % k;
  return folds;
}

namespace {

int FoldCount(const std::vector<int>& folds) {
  return folds.empty() ? 0 : *std::max_element(folds.begin(), folds.end()) + 1;
}

void Split(const std::vector<int>& folds, int fold, std::vector<int>* train,
           std::vector<int>* test) {
  train->clear();
  test->clear();
  for (std::size_t i = 0; i < folds.size(); ++i)
    (folds[i] == fold ? test : train)->push_back(static_cast<int>(i));
}

// Held-out predictions of every sample, one matrix per ridge.
std::vector<Eigen::MatrixXd> Predictions(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                                         const std::vector<int>& folds,
                                         const std::vector<double>& ridges) {
  std::vector<Eigen::MatrixXd> predicted(ridges.size(), Eigen::MatrixXd(y.rows(), y.cols()));
  std::vector<int> train, test;
  for (int f = 0; f < FoldCount(folds); ++f) {
    Split(folds, f, &train, &test);
    if (test.empty()) continue;
    if (train.size() < 2)
      throw std::invalid_argument("a fold leaves fewer than 2 training samples");
    const RidgeProblem problem(SelectRows(x, train), SelectRows(y, train));
    for (std::size_t r = 0; r < ridges.size(); ++r) {
      const LinearMap map = problem.Solve(ridges[r]);
      for (int i : test) predicted[r].row(i) = map.Apply(x.row(i).transpose()).transpose();
    }
  }
  return predicted;
}

}  // namespace

double ChooseRidge(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                   const std::vector<int>& folds, const CrossValidationOptions& options) {
  // Outputs are weighed by their variance, so one with large units does not decide alone.
  const Eigen::RowVectorXd var =
      ((y.rowwise() - y.colwise().mean()).colwise().squaredNorm() / double(y.rows()))
          .unaryExpr([](double v) { return v > 1e-12 ? v : 1.0; });
  const std::vector<Eigen::MatrixXd> predicted = Predictions(x, y, folds, options.ridges);
  double best = options.ridges.front(), best_error = std::numeric_limits<double>::infinity();
  for (std::size_t r = 0; r < options.ridges.size(); ++r) {
    const Eigen::MatrixXd e = predicted[r] - y;
    const double error = (e.colwise().squaredNorm().array() / var.array()).sum();
    if (error < best_error) best_error = error, best = options.ridges[r];
  }
  return best;
}

MapReport CrossValidateMap(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                           const std::vector<std::string>& outputs, const std::vector<int>& groups,
                           const CrossValidationOptions& options) {
  const int n = static_cast<int>(x.rows());
  const std::vector<int> folds = AssignFolds(n, groups, options);
  MapReport report;
  report.outputs = outputs;
  report.samples = n;
  report.folds = FoldCount(folds);
  report.scheme = groups.empty()
                      ? std::to_string(report.folds) + "-fold"
                      : "leave-one-group-out (" + std::to_string(report.folds) + " groups)";
  Eigen::MatrixXd predicted(y.rows(), y.cols());
  std::vector<int> train, test;
  for (int f = 0; f < report.folds; ++f) {
    Split(folds, f, &train, &test);
    if (test.empty()) continue;
    const Eigen::MatrixXd xt = SelectRows(x, train), yt = SelectRows(y, train);
    CrossValidationOptions inner = options;
    const double ridge = ChooseRidge(xt, yt, AssignFolds(int(train.size()), {}, inner), inner);
    const LinearMap map = FitLinearMap(xt, yt, ridge);
    for (int i : test) predicted.row(i) = map.Apply(x.row(i).transpose()).transpose();
  }
  for (Eigen::Index k = 0; k < y.cols(); ++k) {
    const double sse = (predicted.col(k) - y.col(k)).squaredNorm();
    const double sst = (y.col(k).array() - y.col(k).mean()).matrix().squaredNorm();
    report.r2.push_back(sst > 0 ? 1.0 - sse / sst : 0.0);
    report.rmse.push_back(std::sqrt(sse / double(n)));
  }
  report.ridge = ChooseRidge(x, y, AssignFolds(n, {}, options), options);
  return report;
}

}  // namespace avp::appearance
