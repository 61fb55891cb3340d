// Internal to the video stage: names for files written under a temporary name and renamed into
// place, so a crash or an exception never leaves a half-written output under the final name.
#pragma once

#include <filesystem>

namespace avp::video::internal {

// "dir/out.mp4" -> "dir/out.partial-<pid>.mp4". The extension is kept last because FFmpeg and
// OpenCV's imgcodecs choose the container/format from it.
std::filesystem::path PartialPath(const std::filesystem::path& path);

}  // namespace avp::video::internal
