// Where the shared test and evaluation data lives: $AVP_DATA_DIR, else ../shared/data beside the
// source tree. Tests skip where it is absent, except where the run says the data must be there
// (AVP_REQUIRE_DATA=1, as .ci/run does): then its absence is an error, not a quiet skip.
#pragma once

#include <filesystem>
#include <optional>

namespace avp {

// The data folder if it exists: $AVP_DATA_DIR if set, otherwise <source>/../shared/data where
// <source> is $AVP_SOURCE_DIR (set by CTest) or the current directory. When it does not exist
// and $AVP_REQUIRE_DATA is 1, throws std::runtime_error naming where it looked.
std::optional<std::filesystem::path> FindDataDir();

// True when $AVP_REQUIRE_DATA is 1: a test must not skip for want of data.
bool DataRequired();

}  // namespace avp
