#include "avpuppet/core/data_dir.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace avp {

bool DataRequired() {
  const char* env = std::getenv("AVP_REQUIRE_DATA");
  return env && std::string(env) == "1";
}

std::optional<std::filesystem::path> FindDataDir() {
  namespace fs = std::filesystem;
  fs::path candidate;
  if (const char* env = std::getenv("AVP_DATA_DIR"); env && *env) {
    candidate = env;
  } else {
    fs::path source = fs::current_path();
    if (const char* dir = std::getenv("AVP_SOURCE_DIR"); dir && *dir) source = dir;
    candidate = source / ".." / "shared" / "data";
  }
  if (fs::is_directory(candidate)) return fs::weakly_canonical(candidate);
  if (DataRequired())
    throw std::runtime_error("AVP_REQUIRE_DATA=1 but there is no data folder at " +
                             candidate.string() + " (set AVP_DATA_DIR)");
  return std::nullopt;
}

}  // namespace avp
