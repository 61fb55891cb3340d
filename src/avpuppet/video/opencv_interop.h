// The only place avpuppet's core types meet OpenCV's. Include it only from .cpp files.
#pragma once

#include <opencv2/core.hpp>

#include "avpuppet/core/types.h"

namespace avp::video {

// A cv::Mat header over the image's pixels (no copy): CV_8UC1 or CV_8UC3. The image must
// outlive the Mat.
inline cv::Mat AsMat(Image& image) {
  return cv::Mat(image.height(), image.width(), CV_8UC(image.channels()), image.data(),
                 image.stride());
}
inline cv::Mat AsMat(const Image& image) {
  return cv::Mat(image.height(), image.width(), CV_8UC(image.channels()),
                 const_cast<std::uint8_t*>(image.data()), image.stride());
}

// Copies an 8-bit 1- or 3-channel Mat into an Image.
Image ToImage(const cv::Mat& mat);

inline cv::Rect2d ToCv(const Box& b) { return {b.left, b.top, b.width, b.height}; }
inline Box FromCv(const cv::Rect2d& r) { return {r.x, r.y, r.width, r.height}; }
inline Box FromCv(const cv::Rect& r) {
  return {double(r.x), double(r.y), double(r.width), double(r.height)};
}

}  // namespace avp::video
