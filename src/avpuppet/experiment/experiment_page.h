// The experiment's page: one self-contained HTML document (style and script inline, nothing
// fetched from elsewhere), served at GET / by ExperimentServer. Its source is
// experiment_page.html beside this header; the build compiles it in.
#pragma once

#include <string_view>

namespace avp::experiment {

std::string_view ExperimentPage();

}  // namespace avp::experiment
