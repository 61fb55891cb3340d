#include "avpuppet/core/paths.h"

namespace avp {

bool StaysInsideFolder(const std::filesystem::path& relative) {
  if (relative.empty() || relative.is_absolute() || relative.has_root_name()) return false;
  for (const std::filesystem::path& part : relative)
    if (part == "..") return false;
  return true;
}

}  // namespace avp
