#include "avpuppet/video/opencv_interop.h"

#include <stdexcept>
#include <string>

namespace avp::video {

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
