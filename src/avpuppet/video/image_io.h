// Still images: load any format OpenCV's imgcodecs reads (JPEG, PNG, PPM, BMP, ...) as BGR.
#pragma once

#include <filesystem>

#include "avpuppet/core/types.h"

namespace avp::video {

// Throws std::runtime_error naming the file if it is missing or cannot be decoded.
Image LoadImage(const std::filesystem::path& path);

// Writes PNG/JPEG by extension, atomically (temporary name, then rename).
void SaveImage(const std::filesystem::path& path, const Image& image);

// True for file extensions LoadImage understands (case-insensitive): .jpg .jpeg .png .ppm .pgm
// .bmp .tif .tiff .webp
bool IsImageFile(const std::filesystem::path& path);

}  // namespace avp::video
