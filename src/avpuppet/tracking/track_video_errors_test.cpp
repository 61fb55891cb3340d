// The track job on inputs that are not there.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "avpuppet/tracking/track_video.h"

namespace avp::tracking {
namespace {

TEST(TrackVideo, AMissingInputIsAClearError) {
  TrackVideoOptions o;
  o.source.path = "/nonexistent/clip.mpg";
  try {
    TrackVideo(o);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/clip.mpg"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace avp::tracking
