// Small order statistics shared by the stages.
#pragma once

#include <vector>

namespace avp {

// The middle element (for an even count, the upper of the two middle ones), by partial sort;
// 0 for no values. Robust levels such as a speaker's open eye or a residual's typical size.
double Median(std::vector<double> values);

}  // namespace avp
