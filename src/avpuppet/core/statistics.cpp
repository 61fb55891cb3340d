#include "avpuppet/core/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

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

}  // namespace avp
