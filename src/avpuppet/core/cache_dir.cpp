#include "avpuppet/core/cache_dir.h"

#include <cstdlib>

namespace avp {

std::optional<std::filesystem::path> UserCacheDir() {
  const auto env = [](const char* name) -> const char* {
    const char* value = std::getenv(name);
    return value && *value ? value : nullptr;
  };
  if (const char* dir = env("AVP_CACHE_DIR")) return std::filesystem::path(dir);
  if (const char* dir = env("XDG_CACHE_HOME")) return std::filesystem::path(dir) / "avpuppet";
  if (const char* home = env("HOME")) return std::filesystem::path(home) / ".cache" / "avpuppet";
  return std::nullopt;
}

}  // namespace avp
