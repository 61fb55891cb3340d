// Opening a camera that does not exist. Kept in its own executable: OpenCV's CAP_ANY probing
// goes through third-party camera backends (libusb enumeration) that leak on exit, which
// LeakSanitizer would otherwise blame on the whole input-error suite.
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "avpuppet/video/video_source.h"

namespace avp::video {
namespace {

TEST(CameraTest, MissingCameraIsAOneLineError) {
  SourceOptions options;
  options.kind = SourceOptions::Kind::kCamera;
  options.camera_index = 63;
  try {
    VideoSource::Open(options);
    FAIL() << "camera 63 opened";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot open camera 63");
  }
}

}  // namespace
}  // namespace avp::video
