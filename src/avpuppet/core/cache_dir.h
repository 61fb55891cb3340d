// The user's cache folder for files avpuppet derives from others and can always make again
// (today: the flat copy of the landmark model). Nothing in it is ever an only copy.
#pragma once

#include <filesystem>
#include <optional>

namespace avp {

// $AVP_CACHE_DIR if set, else $XDG_CACHE_HOME/avpuppet, else $HOME/.cache/avpuppet; nullopt
// when none of them is set (the caller then works without a cache). The folder is not created.
std::optional<std::filesystem::path> UserCacheDir();

}  // namespace avp
