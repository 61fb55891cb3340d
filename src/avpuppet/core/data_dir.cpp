#include "avpuppet/core/data_dir.h"

#include <cstdlib>

namespace avp {

std::optional<std::filesystem::path> FindDataDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("AVP_DATA_DIR"); env && *env) {
    if (fs::is_directory(env)) return fs::path(env);
    return std::nullopt;
  }
  fs::path source = fs::current_path();
  if (const char* env = std::getenv("AVP_SOURCE_DIR"); env && *env) source = env;
  fs::path candidate = source / ".." / "shared" / "data";
  if (fs::is_directory(candidate)) return fs::weakly_canonical(candidate);
  return std::nullopt;
}

}  // namespace avp
