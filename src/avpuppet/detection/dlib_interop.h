// The only place avpuppet's core types meet dlib's. Include it only from .cpp files.
//
// dlib rectangles are inclusive: right = left + width - 1. dlib's shape predictor maps its
// unit-box shape to the rectangle's corners (0,0) -> tl, (1,1) -> br.
#pragma once

#include <dlib/geometry/rectangle.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_processing/full_object_detection.h>
#include <dlib/opencv/cv_image.h>

#include <cmath>

#include "avpuppet/core/types.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::detection {

// dlib's frontal face detector, built once per process. get_frontal_face_detector() decodes its
// embedded, entropy-coded model (most of a command's start-up), so the decoded detector is kept
// in the user's cache folder in dlib's plain serialisation, named by dlib's version and checked
// by a digest; a missing, damaged or unwritable cache only means decoding it again. Callers copy
// it (object_detector is not thread-safe to share, but copies are independent and cheap).
const dlib::frontal_face_detector& SharedFrontalFaceDetector();

// What SharedFrontalFaceDetector() holds, loaded anew: from the cache if it is there and intact,
// else decoded (and the cache written). For tests; commands use the shared one.
dlib::frontal_face_detector LoadFrontalFaceDetector();

inline dlib::rectangle ToDlib(const Box& b) {
  return dlib::rectangle(std::lround(b.left), std::lround(b.top),
                         std::lround(b.left + b.width - 1.0), std::lround(b.top + b.height - 1.0));
}

inline Box FromDlib(const dlib::rectangle& r) {
  return {double(r.left()), double(r.top()), double(r.width()), double(r.height())};
}

inline Shape68 FromDlib(const dlib::full_object_detection& d) {
  Shape68 s;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const dlib::point& p = d.part(static_cast<unsigned long>(i));
    s[i] = {double(p.x()), double(p.y())};
  }
  return s;
}

// Calls f with a dlib image view over `image` (no copy): cv_image<bgr_pixel> for colour,
// cv_image<unsigned char> for grey.
template <typename F>
decltype(auto) WithDlibImage(const Image& image, F&& f) {
  cv::Mat mat = video::AsMat(image);
  if (image.channels() == 1) {
    dlib::cv_image<unsigned char> view(mat);
    return f(view);
  }
  dlib::cv_image<dlib::bgr_pixel> view(mat);
  return f(view);
}

}  // namespace avp::detection
