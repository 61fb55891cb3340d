// Opening a camera that does not exist (/dev/video63): a one-line error, without loading
// libavdevice.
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
    EXPECT_STREQ(e.what(), "cannot open camera 63: there is no /dev/video63");
  }
}

}  // namespace
}  // namespace avp::video
