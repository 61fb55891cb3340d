#include "avpuppet/video/opencv_interop.h"

#include <cstdlib>

#include <stdexcept>
#include <string>

namespace avp::video {

void QuietFfmpegLogs() {
  // 0 is AV_LOG_PANIC: only messages about to abort the process.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "0", /*overwrite=*/0);
}

Image ToImage(const cv::Mat& mat) {
  if (mat.depth() != CV_8U || (mat.channels() != 1 && mat.channels() != 3)) {
    throw std::runtime_error("ToImage: expected an 8-bit 1- or 3-channel image, got type " +
                             std::to_string(mat.type()));
  }
  Image image(mat.cols, mat.rows, mat.channels());
  if (image.empty()) return image;
  // copyTo into a header over the Image's buffer handles non-continuous (ROI) sources.
  cv::Mat dst = AsMat(image);
  mat.copyTo(dst);
  return image;
}

}  // namespace avp::video
