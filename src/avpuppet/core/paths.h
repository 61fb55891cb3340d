// Paths that files of ours name relative to their own folder (crops in a selection, frames in a
// review, stimuli in a manifest). Such a path may come from a hand-edited file or the network, so
// it is used only if it stays inside the folder.
#pragma once

#include <filesystem>

namespace avp {

// True for a non-empty relative path without a root and without "..".
bool StaysInsideFolder(const std::filesystem::path& relative);

}  // namespace avp
