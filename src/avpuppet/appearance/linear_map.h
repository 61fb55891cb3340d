// Linear maps from appearance coefficients to parameters (paper section 3.4): least squares with
// a small ridge term on standardised coefficients, the ridge chosen by cross-validation, and an
// honest accuracy figure from nested cross-validation (the ridge is chosen inside each training
// fold, never on the frames it is scored on).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace avp::appearance {

struct LinearMap {
  Eigen::VectorXd mean;       // per coefficient, subtracted first
  Eigen::VectorXd scale;      // per coefficient, 1 / SD (0 for a constant coefficient)
  Eigen::MatrixXd weights;    // outputs x coefficients, on standardised coefficients
  Eigen::VectorXd intercept;  // per output
  double ridge = 0.0;         // the penalty it was fitted with (on standardised coefficients)

  int Inputs() const { return static_cast<int>(mean.size()); }
  int Outputs() const { return static_cast<int>(intercept.size()); }
  // x: one row of coefficients. Throws std::invalid_argument for a wrong length.
  Eigen::VectorXd Apply(const Eigen::VectorXd& x) const;
};

// Minimises |Y - X W^T - b|^2 + ridge * n * |W|^2 on standardised X (rows are samples). The
// penalty scales with the sample count, so one ridge value means the same at any n.
LinearMap FitLinearMap(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, double ridge);

struct CrossValidationOptions {
  // Candidate ridge values; the one with the lowest cross-validated squared error wins.
  std::vector<double> ridges = {1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0, 3.0, 10.0};
  int folds = 5;          // when no groups are given: folds of shuffled samples
  unsigned seed = 12345;  // for the shuffle
};

// Cross-validated fit quality per output.
struct MapReport {
  std::vector<std::string> outputs;
  std::vector<double> r2;  // 1 - SSE / SST of the held-out predictions (may be < 0)
  std::vector<double> rmse;
  double ridge = 0.0;  // the ridge chosen on all samples (the final map's)
  int samples = 0;
  int folds = 0;
  std::string scheme;  // "5-fold" or "leave-one-group-out (5 groups)"
};

// The fold of each sample: by `groups` if given (one fold per distinct group value: e.g. leave
// one talker out), otherwise `options.folds` shuffled folds.
std::vector<int> AssignFolds(int samples, const std::vector<int>& groups,
                             const CrossValidationOptions& options);

// The ridge with the lowest squared error over the folds.
double ChooseRidge(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                   const std::vector<int>& folds, const CrossValidationOptions& options);

// Nested cross-validation: for each outer fold, the ridge is chosen by an inner shuffled
// cross-validation on the training part, then the held-out part is predicted.
MapReport CrossValidateMap(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                           const std::vector<std::string>& outputs, const std::vector<int>& groups,
                           const CrossValidationOptions& options);

// Speaker normalisation: subtracts from each row the mean row of its group (a talker). It needs
// no labels, only each talker's frames, and lets a map trained on some talkers read others.
void CentreByGroup(Eigen::MatrixXd* x, const std::vector<int>& groups);

// Rows `rows` of m.
Eigen::MatrixXd SelectRows(const Eigen::MatrixXd& m, const std::vector<int>& rows);

}  // namespace avp::appearance
