#include "avpuppet/analysis/psychometric.h"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <tuple>

namespace avp::analysis {
namespace {

double Sigmoid(double z) {
  return z >= 0 ? 1 / (1 + std::exp(-z)) : std::exp(z) / (1 + std::exp(z));
}

double NormalQuantile(double confidence) {
  return boost::math::quantile(boost::math::normal(), 0.5 + confidence / 2);
}

// The levels that enter the likelihood: with trials, and Clear only when a lapse is fitted.
std::vector<LevelCount> FittedLevels(const std::vector<LevelCount>& levels, bool with_clear) {
  std::vector<LevelCount> out;
  for (const LevelCount& l : levels)
    if (l.trials > 0 && (l.snr || with_clear)) out.push_back(l);
  return out;
}

struct Parameters {
  double alpha, beta, lambda;
};

}  // namespace

bool PsychometricOptions::Check(std::string* error) const {
  if (!(floor >= 0 && floor < 1)) {
    *error = "the floor (chance) must be in [0, 1)";
    return false;
  }
  if (max_lapse && !(*max_lapse > 0 && *max_lapse < 1 - floor)) {
    *error = "the lapse bound must be in (0, 1 - floor)";
    return false;
  }
  if (!(confidence > 0 && confidence < 1)) {
    *error = "the confidence level must be in (0, 1)";
    return false;
  }
  if (max_iterations < 1) {
    *error = "max_iterations must be at least 1";
    return false;
  }
  if (bootstrap != 0 && (bootstrap < 100 || bootstrap > 100000)) {
    *error = "the bootstrap samples must be 0 (none) or 100..100000";
    return false;
  }
  return true;
}

double PsychometricValue(const Snr& snr, double threshold_db, double slope_per_db, double floor,
                         double lapse) {
  if (!snr) return 1 - lapse;
  return floor + (1 - floor - lapse) * Sigmoid(slope_per_db * (*snr - threshold_db));
}

LogLikelihood PsychometricLogLikelihood(const std::vector<LevelCount>& levels, double floor,
                                        double threshold_db, double slope_per_db, double lapse) {
  LogLikelihood ll;
  const double s = 1 - floor - lapse;
  for (const LevelCount& l : levels) {
    if (l.trials <= 0) continue;
    const double k = l.correct, n_k = l.trials - l.correct;
    // psi, 1 - psi (without cancellation), and psi's first and second derivatives in
    // (alpha, beta, lambda).
    double psi, not_psi, d[3], dd[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    if (!l.snr) {
      psi = 1 - lapse;
      not_psi = lapse;
      d[0] = d[1] = 0;
      d[2] = -1;
    } else {
      const double u = *l.snr - threshold_db;
      const double z = slope_per_db * u;
      const double f = Sigmoid(z), not_f = Sigmoid(-z);
      const double f1 = f * not_f, f2 = f1 * (not_f - f);  // dF/dz, d2F/dz2
      psi = floor + s * f;
      not_psi = lapse + s * not_f;
      d[0] = -s * f1 * slope_per_db;
      d[1] = s * f1 * u;
      d[2] = -f;
      dd[0][0] = s * f2 * slope_per_db * slope_per_db;
      dd[0][1] = dd[1][0] = -s * (f2 * slope_per_db * u + f1);
      dd[1][1] = s * f2 * u * u;
      dd[0][2] = dd[2][0] = f1 * slope_per_db;
      dd[1][2] = dd[2][1] = -f1 * u;
    }
    // Terms with no trials contribute nothing, even where their probability is 0.
    ll.value += (k > 0 ? k * std::log(psi) : 0) + (n_k > 0 ? n_k * std::log(not_psi) : 0);
    const double g1 = (k > 0 ? k / psi : 0) - (n_k > 0 ? n_k / not_psi : 0);
    const double g2 = -(k > 0 ? k / (psi * psi) : 0) - (n_k > 0 ? n_k / (not_psi * not_psi) : 0);
    for (int a = 0; a < 3; ++a) {
      ll.gradient[a] += g1 * d[a];
      for (int b = 0; b < 3; ++b) ll.hessian[a][b] += g2 * d[a] * d[b] + g1 * dd[a][b];
    }
  }
  return ll;
}

namespace {

// The maximum likelihood fit, from `start` when given (a bootstrap refit starts at the fit it
// resamples), else from the best point of a coarse grid. No bootstrap.
PsychometricFit FitFrom(const std::vector<LevelCount>& all_levels,
                        const PsychometricOptions& options,
                        const std::optional<Parameters>& start) {
  const bool fit_lapse = options.max_lapse.has_value();
  const double max_lapse = options.max_lapse.value_or(0.0);
  const std::vector<LevelCount> levels = FittedLevels(all_levels, fit_lapse);
  PsychometricFit fit;
  fit.floor = options.floor;
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min, min_step = x_min;
  std::vector<double> xs;
  for (const LevelCount& l : levels) {
    fit.trials += l.trials;
    if (l.snr) xs.push_back(*l.snr), fit.levels++;
  }
  std::sort(xs.begin(), xs.end());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    x_min = std::min(x_min, xs[i]), x_max = std::max(x_max, xs[i]);
    if (i > 0 && xs[i] > xs[i - 1]) min_step = std::min(min_step, xs[i] - xs[i - 1]);
  }
  if (fit.levels < 2 || !(x_max > x_min)) {
    fit.note = "fewer than two noise levels with trials";
    return fit;
  }
  const auto ll_at = [&](const Parameters& p) {
    return PsychometricLogLikelihood(levels, options.floor, p.alpha, p.beta, p.lambda);
  };

  // Start from the best point of a coarse grid, so Newton begins on the right side of the hill.
  Parameters p{0, 0, 0};
  double best = -std::numeric_limits<double>::infinity();
  const double range = x_max - x_min;
  if (start) {
    p = *start;
  } else {
    for (double alpha = x_min - range; alpha <= x_max + range + 1e-9; alpha += range / 40)
      for (double beta : {0.02, 0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2})
        for (double lambda : {0.0, 0.5 * max_lapse}) {
          const Parameters q{alpha, beta, lambda};
          const double v = ll_at(q).value;
          if (v > best) best = v, p = q;
        }
  }

  // Damped Newton (Levenberg-Marquardt on the log-likelihood) with the lapse held in its box:
  // at a bound with the gradient pointing out, it leaves the step.
  double mu = 0.0;
  LogLikelihood ll = ll_at(p);
  bool converged = false;
  for (fit.iterations = 0; fit.iterations < options.max_iterations && !converged;
       ++fit.iterations) {
    std::vector<int> active = {0, 1};
    if (fit_lapse) {
      const bool low = p.lambda <= 0 && ll.gradient[2] <= 0;
      const bool high = p.lambda >= max_lapse && ll.gradient[2] >= 0;
      if (!low && !high) active.push_back(2);
    }
    const int n = int(active.size());
    Eigen::MatrixXd information(n, n);
    Eigen::VectorXd gradient(n);
    for (int a = 0; a < n; ++a) {
      gradient[a] = ll.gradient[active[a]];
      for (int b = 0; b < n; ++b) information(a, b) = -ll.hessian[active[a]][active[b]];
    }
    bool stepped = false;
    for (int attempt = 0; attempt < 40 && !stepped; ++attempt) {
      Eigen::MatrixXd damped = information;
      for (int a = 0; a < n; ++a) damped(a, a) += mu * std::max(std::abs(information(a, a)), 1e-12);
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(damped);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
          (ldlt.vectorD().array() <= 0).any()) {
        mu = std::max(mu * 10, 1e-4);
        continue;
      }
      const Eigen::VectorXd step = ldlt.solve(gradient);
      Parameters q = p;
      double* values[3] = {&q.alpha, &q.beta, &q.lambda};
      for (int a = 0; a < n; ++a) *values[active[a]] += step[a];
      q.lambda = std::clamp(q.lambda, 0.0, max_lapse);
      const LogLikelihood next = ll_at(q);
      if (std::isfinite(next.value) && next.value >= ll.value - 1e-12) {
        const double moved = std::max({std::abs(q.alpha - p.alpha), std::abs(q.beta - p.beta),
                                       std::abs(q.lambda - p.lambda)});
        converged = moved < 1e-11 * (1 + std::abs(p.alpha)) ||
                    (next.value - ll.value < 1e-14 && gradient.norm() < 1e-8);
        p = q, ll = next, stepped = true;
        mu *= 0.1;
        if (mu < 1e-12) mu = 0;
      } else {
        mu = std::max(mu * 10, 1e-4);
      }
    }
    if (!stepped) break;  // no ascent left at machine precision: a maximum
  }

  fit.threshold_db = p.alpha;
  fit.slope_per_db = p.beta;
  fit.lapse = p.lambda;
  fit.log_likelihood = ll.value;
  fit.lapse_at_bound = fit_lapse && (p.lambda <= 0 || p.lambda >= max_lapse);
  if (!(p.beta > 0)) {
    fit.note = "proportion correct does not rise with SNR";
    return fit;
  }
  if (p.beta * min_step > 15) {
    fit.steep = true;
    fit.note = "the step from floor to ceiling lies between two tested SNRs: slope undefined";
    return fit;
  }
  const double margin = std::max(range, 10.0);
  if (p.alpha < x_min - margin || p.alpha > x_max + margin) {
    fit.note = "the data do not bracket the threshold";
    return fit;
  }

  // Intervals from the observed information of the free parameters.
  const int n = fit_lapse && !fit.lapse_at_bound ? 3 : 2;
  Eigen::MatrixXd information(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) information(a, b) = -ll.hessian[a][b];
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(information);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || (ldlt.vectorD().array() <= 0).any()) {
    fit.note = "the information matrix is singular at the maximum: no intervals";
    return fit;
  }
  const Eigen::MatrixXd covariance = ldlt.solve(Eigen::MatrixXd::Identity(n, n));
  const double z = NormalQuantile(options.confidence);
  fit.threshold_se = std::sqrt(covariance(0, 0));
  fit.slope_se = std::sqrt(covariance(1, 1));
  if (n == 3) fit.lapse_se = std::sqrt(covariance(2, 2));
  fit.threshold_ci = Interval{p.alpha - z * *fit.threshold_se, p.alpha + z * *fit.threshold_se};
  fit.slope_ci = Interval{p.beta - z * *fit.slope_se, p.beta + z * *fit.slope_se};
  fit.usable = true;
  if (p.alpha < x_min || p.alpha > x_max) fit.note = "threshold outside the tested SNRs";
  if (fit.lapse_at_bound)
    fit.note += std::string(fit.note.empty() ? "" : "; ") + "lapse rate at its bound " +
                (p.lambda <= 0 ? "0" : "(the maximum)") + ", held there for the intervals";
  return fit;
}

// The percentile interval of the samples that are not NaN (infinite ones count), by nearest
// rank; nullopt with fewer than 20 of them or a lower end that is infinite (the upper end may
// be: a slope whose steep refits are more than the upper tail).
std::optional<Interval> PercentileInterval(const std::vector<double>& samples, double confidence) {
  std::vector<double> kept;
  for (double v : samples)
    if (!std::isnan(v)) kept.push_back(v);
  if (kept.size() < 20) return std::nullopt;
  std::sort(kept.begin(), kept.end());
  const double tail = (1 - confidence) / 2, last = double(kept.size() - 1);
  const Interval i{kept[static_cast<std::size_t>(std::lround(tail * last))],
                   kept[static_cast<std::size_t>(std::lround((1 - tail) * last))]};
  if (!std::isfinite(i.low)) return std::nullopt;
  return i;
}

}  // namespace

PsychometricFit FitPsychometric(const std::vector<LevelCount>& all_levels,
                                const PsychometricOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument("psychometric fit: " + error);
  PsychometricFit fit = FitFrom(all_levels, options, std::nullopt);
  if (!fit.usable || options.bootstrap == 0) return fit;
  // Counts drawn from the fitted function at the fitted levels, with their trials.
  const std::vector<LevelCount> levels = FittedLevels(all_levels, options.max_lapse.has_value());
  const Parameters at{fit.threshold_db, fit.slope_per_db, fit.lapse};
  std::mt19937_64 random(options.seed);
  std::vector<double> slopes;
  fit.threshold_samples.reserve(static_cast<std::size_t>(options.bootstrap));
  for (int k = 0; k < options.bootstrap; ++k) {
    std::vector<LevelCount> drawn = levels;
    for (LevelCount& l : drawn)
      if (l.trials > 0) {
        std::binomial_distribution<int> binomial(
            l.trials, PsychometricValue(l.snr, at.alpha, at.beta, fit.floor, at.lambda));
        l.correct = binomial(random);
      }
    const PsychometricFit refit = FitFrom(drawn, options, at);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const bool located = refit.usable || refit.steep;
    fit.threshold_samples.push_back(located ? refit.threshold_db : nan);
    slopes.push_back(refit.usable ? refit.slope_per_db
                                  : (refit.steep ? std::numeric_limits<double>::infinity() : nan));
    fit.bootstrap_usable += refit.usable;
    fit.bootstrap_steep += refit.steep;
  }
  fit.threshold_boot_ci = PercentileInterval(fit.threshold_samples, options.confidence);
  fit.slope_boot_ci = PercentileInterval(slopes, options.confidence);
  const int lost = options.bootstrap - fit.bootstrap_usable - fit.bootstrap_steep;
  std::string said;
  if (fit.bootstrap_steep > 0)
    said = std::to_string(fit.bootstrap_steep) + " of " + std::to_string(options.bootstrap) +
           " bootstrap refits steep (slope infinite)";
  if (lost > 0)
    said += std::string(said.empty() ? "" : ", ") + std::to_string(lost) +
            (said.empty() ? " of " + std::to_string(options.bootstrap) : std::string()) +
            " without a threshold (left out)";
  if (!said.empty()) fit.note += std::string(fit.note.empty() ? "" : "; ") + said;
  return fit;
}

std::vector<ParticipantPsychometric> FitParticipants(const std::vector<CellScore>& cells,
                                                     const PsychometricOptions& options) {
  std::map<std::tuple<std::string, std::string, int>, std::map<Snr, LevelCount>> pooled;
  for (const CellScore& c : cells) {
    LevelCount& l = pooled[{c.group, c.participant, static_cast<int>(c.modality)}][c.snr];
    l.snr = c.snr;
    l.trials += c.trials;
    l.correct += c.correct;
  }
  std::vector<ParticipantPsychometric> out;
  for (const auto& [key, by_snr] : pooled) {
    ParticipantPsychometric p;
    p.group = std::get<0>(key);
    p.participant = std::get<1>(key);
    p.modality = static_cast<Modality>(std::get<2>(key));
    for (const auto& [snr, level] : by_snr) p.levels.push_back(level);
    // Each fit's bootstrap draws of its own, so that two fits' samples are independent.
    PsychometricOptions own = options;
    own.seed = options.seed ^ std::hash<std::string>{}(p.group + '\n' + p.participant + '\n' +
                                                       std::string(ModalityName(p.modality)));
    p.fit = FitPsychometric(p.levels, own);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<AvBenefit> AudiovisualBenefits(const std::vector<ParticipantPsychometric>& fits,
                                           double confidence) {
  const double z = NormalQuantile(confidence);
  std::map<std::pair<std::string, int>, const ParticipantPsychometric*> by;
  for (const ParticipantPsychometric& f : fits)
    if (f.fit.usable) by[{f.participant, static_cast<int>(f.modality)}] = &f;
  std::vector<AvBenefit> out;
  for (const auto& [auditory, visual] :
       {std::pair{Modality::kHAO, Modality::kHAV}, std::pair{Modality::kAAO, Modality::kAAV}})
    for (const ParticipantPsychometric& f : fits) {
      if (f.modality != auditory || !f.fit.usable) continue;
      const auto it = by.find({f.participant, static_cast<int>(visual)});
      if (it == by.end()) continue;
      const PsychometricFit &ao = f.fit, &av = it->second->fit;
      AvBenefit b{f.group, f.participant, auditory, visual, ao.threshold_db - av.threshold_db};
      if (ao.threshold_se && av.threshold_se) {
        b.se = std::hypot(*ao.threshold_se, *av.threshold_se);
        b.ci = Interval{b.benefit_db - z * *b.se, b.benefit_db + z * *b.se};
      }
      if (!ao.threshold_samples.empty() &&
          ao.threshold_samples.size() == av.threshold_samples.size()) {
        std::vector<double> differences;
        for (std::size_t k = 0; k < ao.threshold_samples.size(); ++k)
          differences.push_back(ao.threshold_samples[k] - av.threshold_samples[k]);
        b.boot_ci = PercentileInterval(differences, confidence);
      }
      out.push_back(b);
    }
  return out;
}

std::vector<AvBenefitSummary> SummariseBenefits(const std::vector<AvBenefit>& benefits,
                                                double confidence) {
  std::vector<AvBenefitSummary> out;
  for (Modality auditory : {Modality::kHAO, Modality::kAAO}) {
    std::vector<double> values;
    AvBenefitSummary s;
    for (const AvBenefit& b : benefits)
      if (b.auditory == auditory) values.push_back(b.benefit_db), s.visual = b.visual;
    if (values.empty()) continue;
    s.auditory = auditory;
    s.participants = int(values.size());
    for (double v : values) s.mean_db += v / double(values.size());
    if (values.size() > 1) {
      double ss = 0;
      for (double v : values) ss += (v - s.mean_db) * (v - s.mean_db);
      s.sd = std::sqrt(ss / double(values.size() - 1));
      const double t = boost::math::quantile(boost::math::students_t(double(values.size() - 1)),
                                             0.5 + confidence / 2);
      const double half = t * *s.sd / std::sqrt(double(values.size()));
      s.ci = Interval{s.mean_db - half, s.mean_db + half};
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace avp::analysis
