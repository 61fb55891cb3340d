// Univariate repeated-measures ANOVA for a fully within-subject factorial design: every subject
// has one value in every cell. Each effect (a main effect or an interaction) is tested against
// its own subject x effect error term, the way SPSS GLM, R's aov with Error(subject/...) and
// statsmodels' AnovaRM do. Sums of squares come from orthonormal contrasts: for an effect, the
// Kronecker product over factors of orthonormal (k-1) x k Helmert rows (factors in the effect)
// or 1/sqrt(k) averaging rows (the others) maps each subject's cell values to q = prod(k-1)
// transformed scores Z; SS_effect = n |mean Z|^2, SS_error = sum of squared deviations of Z
// from its mean, df = (q, q (n-1)).
//
// Sphericity: the Greenhouse-Geisser epsilon from S, the sample covariance of Z,
// eps = tr(S)^2 / (q tr(S^2)) (Greenhouse & Geisser 1959; Maxwell & Delaney ch. 12), corrects
// both df; Mauchly's W = det(S) / (tr(S)/q)^q with Bartlett's chi-square approximation
// chi2 = -(n - 1 - (2q^2 + q + 2) / (6q)) ln W on q(q+1)/2 - 1 df. Both only where q > 1.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace avp::analysis {

struct WithinFactor {
  std::string name;
  int levels = 2;
};

struct MauchlyTest {
  double w = 1.0;
  double chi2 = 0.0;
  double df = 0.0;
  double p = 1.0;
};

struct AnovaEffect {
  std::string name;          // "modality", "modality:vowel", ...
  std::vector<int> factors;  // indices into the factor list
  double ss = 0.0;
  double ss_error = 0.0;
  double df_num = 0.0;
  double df_den = 0.0;
  // nullopt when there is no error variance (every subject shows the same effect exactly).
  std::optional<double> f;
  std::optional<double> p;
  double partial_eta2 = 0.0;  // SS / (SS + SS_error)
  // Greenhouse-Geisser: 1 for an effect with one df; the corrected df are eps * df.
  double gg_epsilon = 1.0;
  std::optional<double> gg_p;
  // Mauchly's test where q > 1 and S is of full rank (n - 1 >= q).
  std::optional<MauchlyTest> mauchly;
  std::string mauchly_note;  // why there is none, where q > 1
};

// `y` has one row per subject and one column per cell, cells in row-major order over
// `factors` (the last factor varies fastest). Effects come in the order of AnovaRM: main
// effects, then two-way interactions, ... (each in factor order). Throws std::invalid_argument
// if y's columns are not the product of the levels, a factor has fewer than 2 levels, or there
// are fewer than 2 subjects.
std::vector<AnovaEffect> RepeatedMeasuresAnova(const std::vector<WithinFactor>& factors,
                                               const Eigen::MatrixXd& y);

// The upper tail P(F > f) of the F distribution with (df_num, df_den) degrees of freedom
// (Boost.Math); df may be fractional (Greenhouse-Geisser).
double FUpperTail(double f, double df_num, double df_den);

}  // namespace avp::analysis
