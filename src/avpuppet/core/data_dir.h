// Where the shared test and evaluation data lives: $AVP_DATA_DIR, else ../shared/data beside the
// source tree. Tests call RequireDataDir() style helpers and skip when it is absent.
#pragma once

#include <filesystem>
#include <optional>

namespace avp {

// The data folder if it exists: $AVP_DATA_DIR if set, otherwise <source>/../shared/data where
// <source> is $AVP_SOURCE_DIR (set by CTest) or the current directory.
std::optional<std::filesystem::path> FindDataDir();

}  // namespace avp
