// Still images as BGR: PNG through libpng and JPEG through libjpeg(-turbo), decoded exactly as
// OpenCV 4.6's cv::imread(IMREAD_COLOR) does (same pixels: alpha dropped, grey and palette
// expanded, 16-bit cut to 8, JPEG EXIF orientation applied); PPM/PGM, BMP, TIFF and WebP through
// FFmpeg's image decoders. Writes PNG and JPEG.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "avpuppet/core/types.h"

namespace avp::video {

// Throws std::runtime_error naming the file if it is missing or cannot be decoded. The format
// is told by the file's first bytes, not its extension.
Image LoadImage(const std::filesystem::path& path);

// A PNG or JPEG file's bytes decoded as LoadImage does. Throws std::runtime_error naming `what`
// if they are neither or do not decode.
Image DecodeImage(std::string_view bytes, const std::string& what);

// Writes PNG/JPEG (quality 95) by extension, atomically (temporary name, then rename). Grey
// images are written grey, colour images as BGR. Throws std::runtime_error naming the file for
// another extension or on any failure, leaving no file behind.
void SaveImage(const std::filesystem::path& path, const Image& image);

// The PNG file's bytes for a 1- or 3-channel image (fast compression, as OpenCV's default).
std::string EncodePng(const Image& image);

// True for file extensions LoadImage understands (case-insensitive): .jpg .jpeg .png .ppm .pgm
// .bmp .tif .tiff .webp
bool IsImageFile(const std::filesystem::path& path);

}  // namespace avp::video
