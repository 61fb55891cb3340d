#include "avpuppet/appearance/linear_map.h"

#include <gtest/gtest.h>

#include <random>

namespace avp::appearance {
namespace {

struct Data {
  Eigen::MatrixXd x, y;
};

// y = x w + b + noise, coefficients on very different scales (as DCT coefficients are).
Data Linear(int n, int p, double noise_sd, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Data d{Eigen::MatrixXd(n, p), Eigen::MatrixXd(n, 2)};
  Eigen::MatrixXd w(p, 2);
  for (int k = 0; k < p; ++k) w(k, 0) = g(rng), w(k, 1) = k < 3 ? 1.0 : 0.0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < p; ++k) d.x(i, k) = g(rng) * (k % 4 == 0 ? 100.0 : 1.0);
  Eigen::MatrixXd scaled = d.x;
  for (int k = 0; k < p; ++k)
    if (k % 4 == 0) scaled.col(k) /= 100.0;
  d.y = scaled * w;
  d.y.col(0).array() += 2.0;
  for (int i = 0; i < n; ++i) d.y(i, 0) += noise_sd * g(rng), d.y(i, 1) += noise_sd * g(rng);
  return d;
}

TEST(LinearMap, RecoversAnExactLinearMap) {
  const Data d = Linear(200, 20, 0.0, 1);
  const LinearMap map = FitLinearMap(d.x, d.y, 1e-8);
  for (int i = 0; i < 10; ++i)
    EXPECT_NEAR((map.Apply(d.x.row(i).transpose()) - d.y.row(i).transpose()).norm(), 0.0, 1e-4);
  EXPECT_EQ(map.Inputs(), 20);
  EXPECT_EQ(map.Outputs(), 2);
  EXPECT_THROW(map.Apply(Eigen::VectorXd::Zero(19)), std::invalid_argument);
}

TEST(LinearMap, MoreCoefficientsThanSamplesUsesTheDualAndAgrees) {
  // Both forms minimise the same objective: fit one problem with p < n, then the same after
  // padding with constant columns (scale 0) so that p > n.
  const Data d = Linear(30, 10, 0.1, 2);
  Eigen::MatrixXd wide(30, 40);
  wide << d.x, Eigen::MatrixXd::Ones(30, 30);
  const LinearMap narrow = FitLinearMap(d.x, d.y, 0.01), dual = FitLinearMap(wide, d.y, 0.01);
  for (int i = 0; i < 5; ++i) {
    Eigen::VectorXd row(40);
    row << d.x.row(i).transpose(), Eigen::VectorXd::Ones(30);
    EXPECT_NEAR((narrow.Apply(d.x.row(i).transpose()) - dual.Apply(row)).norm(), 0.0, 1e-8);
  }
}

TEST(LinearMap, CrossValidatedR2MatchesTheNoise) {
  // Signal variance of output 1 is 3 (three unit weights), noise 0.5^2: R^2 about 3/3.25.
  const Data d = Linear(400, 20, 0.5, 3);
  const MapReport report = CrossValidateMap(d.x, d.y, {"a", "b"}, {}, {});
  EXPECT_EQ(report.scheme, "5-fold");
  EXPECT_EQ(report.samples, 400);
  EXPECT_NEAR(report.r2[1], 3.0 / 3.25, 0.04);
  EXPECT_NEAR(report.rmse[1], 0.5, 0.06);
  EXPECT_LE(report.ridge, 0.01);  // plenty of data: little shrinkage
}

TEST(LinearMap, PureNoiseIsNotFitted) {
  Data d = Linear(60, 40, 0.0, 4);
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 60; ++i) d.y(i, 0) = g(rng), d.y(i, 1) = g(rng);
  const MapReport report = CrossValidateMap(d.x, d.y, {"a", "b"}, {}, {});
  EXPECT_LT(report.r2[0], 0.1);
  EXPECT_GE(report.ridge, 1.0);  // the largest ridges win when there is nothing to learn
}

TEST(LinearMap, FoldsByGroup) {
  const std::vector<int> groups = {7, 7, 3, 3, 3, 9};
  const std::vector<int> folds = AssignFolds(6, groups, {});
  EXPECT_EQ(folds, (std::vector<int>{1, 1, 0, 0, 0, 2}));
  const std::vector<int> shuffled = AssignFolds(10, {}, {});
  for (int f = 0; f < 5; ++f) EXPECT_EQ(std::count(shuffled.begin(), shuffled.end(), f), 2);
  EXPECT_THROW(AssignFolds(5, groups, {}), std::invalid_argument);
}

TEST(LinearMap, CentreByGroupRemovesEachGroupsMean) {
  Eigen::MatrixXd x(4, 2);
  x << 1, 2, 3, 4, 10, 10, 20, 30;
  CentreByGroup(&x, {0, 0, 1, 1});
  Eigen::MatrixXd expected(4, 2);
  expected << -1, -1, 1, 1, -5, -10, 5, 10;
  EXPECT_TRUE(x.isApprox(expected));
}

}  // namespace
}  // namespace avp::appearance
