#include "avpuppet/core/cache_dir.h"

#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include "avpuppet/core/atomic_file.h"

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

void WriteCacheFile(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code error;
  std::filesystem::create_directories(path.parent_path(), error);
  if (error) return;
  try {
    WriteFileAtomically(path, bytes);
  } catch (const std::runtime_error&) {
  }
}

}  // namespace avp
