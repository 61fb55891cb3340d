// Framing like the speaker: the camera moved so that two points land where the speaker's eye
// corners are, and the speaker's framing taken from a track.
#include "avpuppet/puppet/framing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avp::puppet {
namespace {

TEST(Framing, TheCornersProjectWhereTheSpeakersAre) {
  render::Camera camera;
  camera.eye = {0.0f, 0.1f, 0.9f};
  camera.target = {0.0f, 0.0f, 0.0f};
  camera.fov_y_deg = 26.0f;
  camera.near_plane = 0.3f;
  camera.far_plane = 3.0f;
  const render::Vec3 right = {-0.045f, 0.03f, 0.07f}, left = {0.045f, 0.03f, 0.07f};
  SpeakerFraming speaker;
  speaker.width = 360;
  speaker.height = 288;
  speaker.eye_mid = {170.0, 130.0};
  speaker.eye_distance = 60.0;
  for (const auto& [w, h] : {std::pair{360, 288}, std::pair{720, 576}, std::pair{640, 288}}) {
    const render::Camera framed = FrameLike(camera, right, left, speaker, h);
    const Point2 a = render::ProjectToImage(framed, w, h, right);
    const Point2 b = render::ProjectToImage(framed, w, h, left);
    const double s = double(h) / speaker.height;
    // The speaker's picture scaled to the height and centred across.
    const double cx = 0.5 * w + (speaker.eye_mid.x - 0.5 * speaker.width) * s;
    EXPECT_NEAR(0.5 * (a.x + b.x), cx, 0.5) << w << "x" << h;
    EXPECT_NEAR(0.5 * (a.y + b.y), speaker.eye_mid.y * s, 0.5) << w << "x" << h;
    EXPECT_NEAR(std::hypot(b.x - a.x, b.y - a.y), speaker.eye_distance * s, 0.5) << w << "x" << h;
    // The view direction and field of view are kept; near and far scale with the distance.
    EXPECT_FLOAT_EQ(framed.fov_y_deg, camera.fov_y_deg);
    EXPECT_LT(framed.near_plane, framed.far_plane);
  }
}

TEST(Framing, OfATrackIsTheMedianOfItsFacesWithLandmarks) {
  std::vector<articulatory::ParamsRecord> track(5);
  for (int i = 0; i < 5; ++i) {
    track[std::size_t(i)].success = i != 1;
    track[std::size_t(i)].has_landmarks = i != 4;
    Shape68& s = track[std::size_t(i)].landmarks;
    s[landmark::kRightEyeOuterCorner] = {100.0 + i, 120.0};
    s[landmark::kLeftEyeOuterCorner] = {160.0 + 3 * i, 120.0};
  }
  const auto f = FramingOfTrack(track, 360, 288);
  ASSERT_TRUE(f);
  // Frames 0, 2, 3: midpoints 130, 134, 136; distances 60, 64, 66.
  EXPECT_DOUBLE_EQ(f->eye_mid.x, 134.0);
  EXPECT_DOUBLE_EQ(f->eye_mid.y, 120.0);
  EXPECT_DOUBLE_EQ(f->eye_distance, 64.0);
  EXPECT_EQ(f->width, 360);
  for (auto& r : track) r.has_landmarks = false;
  EXPECT_FALSE(FramingOfTrack(track, 360, 288));
}

}  // namespace
}  // namespace avp::puppet
