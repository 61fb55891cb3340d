#include "avpuppet/core/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace avp {

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * double(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto below = values.begin() + static_cast<std::ptrdiff_t>(lo);
  std::nth_element(values.begin(), below, values.end());
  const double a = *below;
  // The next order statistic is the smallest of the values above rank lo.
  const double b = lo + 1 < values.size() ? *std::min_element(below + 1, values.end()) : a;
  return a + (pos - double(lo)) * (b - a);
}

double Median(std::vector<double> values) { return Percentile(std::move(values), 50.0); }

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = a.size();
  if (n != b.size() || n < 2) return nan;
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= double(n), mb /= double(n);
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  if (saa <= 0 || sbb <= 0) return nan;
  return sab / std::sqrt(saa * sbb);
}

}  // namespace avp
