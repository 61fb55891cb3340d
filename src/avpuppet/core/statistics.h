// Order statistics shared by the stages, with one definition everywhere: the percentile
// interpolates linearly between the order statistics at rank p/100 * (n - 1) (Hyndman & Fan's
// type 7, numpy's default), so the median of an even count is the mean of the two middle values.
#pragma once

#include <vector>

namespace avp {

// The p-th percentile (p in [0, 100], clamped) of `values`, by partial sort; 0 for no values.
// Robust levels such as a speech floor, a lid's open level or a residual's typical size.
double Percentile(std::vector<double> values, double p);
// Percentile(values, 50): for an even count, the mean of the two middle values.
double Median(std::vector<double> values);

// Pearson's correlation of the paired values a[i], b[i] (two-pass, about the means); NaN when
// the sizes differ, there are fewer than 2 pairs, or either has no variance.
double Correlation(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace avp
