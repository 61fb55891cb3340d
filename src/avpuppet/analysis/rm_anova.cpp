#include "avpuppet/analysis/rm_anova.h"

#include <Eigen/Dense>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace avp::analysis {
namespace {

// (k-1) x k orthonormal contrasts orthogonal to the constant (normalised Helmert rows).
Eigen::MatrixXd OrthonormalContrasts(int k) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(k - 1, k);
  for (int r = 0; r < k - 1; ++r) {
    const double scale = 1.0 / std::sqrt(double(r + 1) * (r + 2));
    for (int j = 0; j <= r; ++j) c(r, j) = scale;
    c(r, r + 1) = -(r + 1) * scale;
  }
  return c;
}

Eigen::MatrixXd Kronecker(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd out(a.rows() * b.rows(), a.cols() * b.cols());
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      out.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
  return out;
}

}  // namespace

double FUpperTail(double f, double df_num, double df_den) {
  const boost::math::fisher_f_distribution<double> dist(df_num, df_den);
  return boost::math::cdf(boost::math::complement(dist, f));
}

std::vector<AnovaEffect> RepeatedMeasuresAnova(const std::vector<WithinFactor>& factors,
                                               const Eigen::MatrixXd& y) {
  const int n = static_cast<int>(y.rows());
  const int k = static_cast<int>(factors.size());
  Eigen::Index cells = 1;
  for (const WithinFactor& f : factors) {
    if (f.levels < 2)
      throw std::invalid_argument("factor " + f.name + " has " + std::to_string(f.levels) +
                                  " level(s); a within-subject factor needs at least 2");
    cells *= f.levels;
  }
  if (k == 0) throw std::invalid_argument("no within-subject factor");
  if (y.cols() != cells)
    throw std::invalid_argument(std::to_string(y.cols()) + " cells per subject, expected " +
                                std::to_string(cells));
  if (n < 2) throw std::invalid_argument("a repeated-measures ANOVA needs at least 2 subjects");

  // Effects by size, then in factor order, as statsmodels lists them.
  std::vector<std::vector<int>> effects;
  for (int size = 1; size <= k; ++size)
    for (unsigned mask = 1; mask < (1u << k); ++mask) {
      if (std::popcount(mask) != size) continue;
      std::vector<int> members;
      for (int i = 0; i < k; ++i)
        if (mask & (1u << i)) members.push_back(i);
      effects.push_back(members);
    }
  std::sort(effects.begin(), effects.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });

  std::vector<AnovaEffect> out;
  for (const std::vector<int>& members : effects) {
    AnovaEffect e;
    e.factors = members;
    Eigen::MatrixXd c = Eigen::MatrixXd::Ones(1, 1);
    for (int i = 0; i < k; ++i) {
      const int levels = factors[std::size_t(i)].levels;
      const bool in = std::find(members.begin(), members.end(), i) != members.end();
      c = Kronecker(
          c, in ? OrthonormalContrasts(levels)
                : Eigen::MatrixXd(Eigen::MatrixXd::Constant(1, levels, 1.0 / std::sqrt(levels))));
      if (in) e.name += (e.name.empty() ? "" : ":") + factors[std::size_t(i)].name;
    }
    const Eigen::MatrixXd z = y * c.transpose();  // n x q
    const int q = static_cast<int>(z.cols());
    const Eigen::RowVectorXd mean = z.colwise().mean();
    const Eigen::MatrixXd centred = z.rowwise() - mean;
    e.ss = n * mean.squaredNorm();
    e.ss_error = centred.squaredNorm();
    e.df_num = q;
    e.df_den = double(q) * (n - 1);
    e.partial_eta2 = e.ss + e.ss_error > 0 ? e.ss / (e.ss + e.ss_error) : 0.0;
    // Relative to the data's scale, an error SS this small is rounding: the F is unbounded.
    const double scale = (z.squaredNorm() + 1.0) * 1e-24;
    if (e.ss_error > scale) {
      e.f = (e.ss / e.df_num) / (e.ss_error / e.df_den);
      e.p = FUpperTail(*e.f, e.df_num, e.df_den);
    }
    if (q > 1) {
      const Eigen::MatrixXd s = centred.transpose() * centred / double(n - 1);
      const double trace = s.trace();
      if (trace > 0) {
        e.gg_epsilon = trace * trace / (q * (s * s).trace());
        if (e.f) e.gg_p = FUpperTail(*e.f, e.gg_epsilon * e.df_num, e.gg_epsilon * e.df_den);
      }
      if (n - 1 < q) {
        e.mauchly_note = "Mauchly's test needs n - 1 >= " + std::to_string(q) + " subjects";
      } else if (trace <= 0) {
        e.mauchly_note = "no variance";
      } else {
        MauchlyTest m;
        // log det via LDLT: S is symmetric positive semi-definite.
        const Eigen::LDLT<Eigen::MatrixXd> ldlt(s);
        const Eigen::VectorXd d = ldlt.vectorD();
        double log_det = 0.0;
        bool singular = false;
        for (Eigen::Index i = 0; i < d.size(); ++i) {
          if (d(i) <= trace * 1e-14) singular = true;
          log_det += std::log(std::max(d(i), 1e-300));
        }
        if (singular) {
          e.mauchly_note = "the covariance of the contrasts is singular";
        } else {
          const double log_w = log_det - q * std::log(trace / q);
          m.w = std::exp(log_w);
          m.df = q * (q + 1) / 2.0 - 1.0;
          m.chi2 = -(n - 1 - (2.0 * q * q + q + 2) / (6.0 * q)) * log_w;
          m.p = m.chi2 > 0 ? boost::math::cdf(boost::math::complement(
                                 boost::math::chi_squared_distribution<double>(m.df), m.chi2))
                           : 1.0;
          e.mauchly = m;
        }
      }
    } else {
      e.gg_p = e.p;
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace avp::analysis
