// The user's cache folder for files avpuppet derives from others and can always make again
// (today: the flat copy of the landmark model). Nothing in it is ever an only copy.
#pragma once

#include <filesystem>
#include <optional>
#include <string_view>

namespace avp {

// $AVP_CACHE_DIR if set, else $XDG_CACHE_HOME/avpuppet, else $HOME/.cache/avpuppet; nullopt
// when none of them is set (the caller then works without a cache). The folder is not created.
std::optional<std::filesystem::path> UserCacheDir();

// Writes `bytes` to `path` in the cache (its folder created, the file written atomically), or
// nothing if that fails: a cache that cannot be written only costs the next run the time to
// make its contents again. Never throws for I/O.
void WriteCacheFile(const std::filesystem::path& path, std::string_view bytes);

}  // namespace avp
