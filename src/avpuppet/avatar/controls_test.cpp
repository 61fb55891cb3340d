#include "avpuppet/avatar/controls.h"

#include <gtest/gtest.h>

#include <fstream>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::avatar {
namespace {

using articulatory::ParamsRecord;

std::vector<ParamsRecord> Track(int frames) {
  std::vector<ParamsRecord> track(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    ParamsRecord& r = track[static_cast<std::size_t>(i)];
    r.frame = i;
    r.timestamp_s = i / 25.0;
    r.success = true;
    r.head_to_image = {2.0, 0.0, 300.0, 200.0};
    r.pose.tz_mm = 600.0;
    r.parameters = {std::sin(i * 0.3), 0.1 * i, -0.5, 0.2, 0.0};
  }
  return track;
}

TEST(ChannelMap, AppliesGainOffsetAndClamp) {
  const ChannelMap c{2.0, 1.0, 0.0, 4.0};
  EXPECT_DOUBLE_EQ(c.Apply(1.0), 3.0);
  EXPECT_DOUBLE_EQ(c.Apply(5.0), 4.0);
  EXPECT_DOUBLE_EQ(c.Apply(-5.0), 0.0);
}

TEST(Controls, JawFollowsJaw1AndMissingFacesHoldTheLastPose) {
  std::vector<ParamsRecord> track = Track(10);
  track[5].success = false;
  const std::vector<AvatarControls> c = ControlsForTrack(track, {});
  ASSERT_EQ(c.size(), 10u);
  EXPECT_GT(c[3].jaw_deg, c[0].jaw_deg);  // sin(0.9) > sin(0)
  EXPECT_DOUBLE_EQ(c[5].jaw_deg, c[4].jaw_deg);
}

TEST(Controls, ClosedRestParametersCloseTheMouth) {
  for (AvatarMapping mapping : {AvatarMapping{}, [] {
                                  AvatarMapping m;
                                  m.jaw1 = {-3.0, 2.0, 0.0, 20.0};  // a mapping with jaw1 flipped
                                  m.lips2 = {0.5, 0.1, 0.0, 0.9};
                                  return m;
                                }()}) {
    std::vector<ParamsRecord> track = Track(1);
    track[0].parameters = ClosedRestParameters(mapping);
    const AvatarControls c = ControlsForTrack(track, mapping)[0];
    EXPECT_NEAR(c.jaw_deg, mapping.jaw1.min, 1e-9);
    EXPECT_NEAR(c.lip_closing, mapping.lips2.max, 1e-9);
    EXPECT_NEAR(c.lip_rounding, 0.0, 1e-9);
    EXPECT_NEAR(c.upper_lip_raise, 0.0, 1e-9);
    EXPECT_NEAR(c.brow_raise, 0.0, 1e-9);
  }
}

TEST(Controls, EyelidsAndTongueGoAcrossAndGapsHoldTheLastValue) {
  std::vector<ParamsRecord> track = Track(4);
  track[0].eyelid = {0.2, 0.3};
  track[0].tongue = {0.5, 1.0, -1.0, 0.5, -0.5};
  track[1].eyelid = {0.9, ParamsRecord::kUnknown};  // the right eye's crop failed
  track[1].tongue = {0.5, ParamsRecord::kUnknown, -2.0, 0.5, -0.5};
  for (const std::vector<AvatarControls>& c : {ControlsForTrack(track, {}), [&] {
                                                 ControlStream stream({}, {});
                                                 std::vector<AvatarControls> out;
                                                 for (const ParamsRecord& r : track)
                                                   out.push_back(stream.Next(r));
                                                 return out;
                                               }()}) {
    EXPECT_DOUBLE_EQ(c[0].eyelid.left, 0.2);
    EXPECT_DOUBLE_EQ(c[0].eyelid.right, 0.3);
    EXPECT_DOUBLE_EQ(c[0].tongue.tb, 1.0);
    EXPECT_DOUBLE_EQ(c[0].tongue.tth, -0.5);
    EXPECT_DOUBLE_EQ(c[0].tongue.jh, 0.0);  // the jaw rotation carries the tongue already
    EXPECT_DOUBLE_EQ(c[1].eyelid.left, 0.9);
    EXPECT_DOUBLE_EQ(c[1].eyelid.right, 0.3);  // held
    EXPECT_DOUBLE_EQ(c[1].tongue.tb, 1.0);     // held
    EXPECT_DOUBLE_EQ(c[1].tongue.td, -2.0);
    // A table without the columns (all NaN from the start): lids open, tongue at rest.
    EXPECT_DOUBLE_EQ(ControlsForTrack(Track(2), {})[1].eyelid.left, 0.0);
  }
}

TEST(Manipulate, DelayShiftsOneParameterInTime) {
  std::vector<ParamsRecord> track = Track(20);
  const std::vector<ParamsRecord> original = track;
  Manipulations m;
  AddDelay(m, "jaw1=80ms");  // two frames at 25 fps
  Manipulate(track, m);
  for (int i = 2; i < 20; ++i)
    EXPECT_DOUBLE_EQ(track[i].parameters[0], original[i - 2].parameters[0]) << i;
  EXPECT_DOUBLE_EQ(track[0].parameters[0], original[0].parameters[0]);
  for (int i = 0; i < 20; ++i) EXPECT_DOUBLE_EQ(track[i].parameters[1], original[i].parameters[1]);
}

TEST(Manipulate, ANegativeDelayMovesTheAvatarBeforeTheSound) {
  std::vector<ParamsRecord> track = Track(20);
  const std::vector<ParamsRecord> original = track;
  Manipulations m;
  AddDelay(m, "lips2=-0.08s");  // two frames early, in seconds
  EXPECT_DOUBLE_EQ(m.delay_ms.at("lips2"), -80.0);
  EXPECT_TRUE(m.NeedsWholeTrack());
  Manipulate(track, m);
  for (int i = 0; i + 2 < 20; ++i)
    EXPECT_DOUBLE_EQ(track[i].parameters[2], original[i + 2].parameters[2]) << i;
  EXPECT_DOUBLE_EQ(track[19].parameters[2], original[19].parameters[2]);  // the last face's
  EXPECT_NE(m.Describe().find("lips2 -80 ms (before the sound)"), std::string::npos)
      << m.Describe();
  // Frame by frame it cannot look ahead: refused, not done wrong.
  EXPECT_THROW(ParameterManipulator{m}, std::invalid_argument);
}

TEST(Manipulate, FreezeAndScale) {
  std::vector<ParamsRecord> track = Track(5);
  Manipulations m;
  AddFreeze(m, "lips1");
  AddScale(m, "lips2=0.5");
  Manipulate(track, m);
  for (const ParamsRecord& r : track) {
    EXPECT_DOUBLE_EQ(r.parameters[1], 0.0);
    EXPECT_DOUBLE_EQ(r.parameters[2], -0.25);
  }
}

TEST(Manipulate, BadFlagsNameTheProblem) {
  Manipulations m;
  EXPECT_THROW(AddDelay(m, "jaw9=80ms"), std::invalid_argument);
  EXPECT_THROW(AddDelay(m, "jaw1=fast"), std::invalid_argument);
  // A value without its unit is refused, not taken as milliseconds.
  for (const char* bad : {"jaw1=-5", "jaw1=80", "jaw1=80m", "jaw1=ms"}) {
    try {
      AddDelay(m, bad);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--delay"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(AddScale(m, "lips2"), std::invalid_argument);
  EXPECT_THROW(AddFreeze(m, "teeth"), std::invalid_argument);
  EXPECT_TRUE(m.delay_ms.empty());
  EXPECT_FALSE(m.NeedsWholeTrack());
  EXPECT_EQ(m.Describe(), "none");
  AddFreeze(m, "tongue");  // a face-state channel: the whole track
  EXPECT_TRUE(m.NeedsWholeTrack());
  AvatarMapping mapping;
  ApplyGainOverride(mapping, "jaw1=1.2");
  EXPECT_DOUBLE_EQ(mapping.jaw1.gain, 1.2);
  EXPECT_THROW(ApplyGainOverride(mapping, "chin=2"), std::invalid_argument);
}

TEST(ControlStream, MatchesTheWholeTrackMapping) {
  // Frame by frame, with the same manipulations, the speech controls are those of the batch
  // mapping (head translation differs by design: first face against the mean).
  std::vector<ParamsRecord> track = Track(30);
  track[7].success = false;
  Manipulations m;
  AddDelay(m, "jaw1=80ms");
  AddScale(m, "lips2=0.5");
  AddFreeze(m, "lips1");
  std::vector<ParamsRecord> manipulated = track;
  Manipulate(manipulated, m);
  const std::vector<AvatarControls> batch = ControlsForTrack(manipulated, {});
  ControlStream stream({}, m);
  for (std::size_t i = 0; i < track.size(); ++i) {
    const AvatarControls c = stream.Next(track[i]);
    EXPECT_DOUBLE_EQ(c.jaw_deg, batch[i].jaw_deg) << i;
    EXPECT_DOUBLE_EQ(c.lip_rounding, batch[i].lip_rounding) << i;
    EXPECT_DOUBLE_EQ(c.lip_closing, batch[i].lip_closing) << i;
  }
}

TEST(Mapping, FileRoundTripAndErrors) {
  testing::TempDir dir;
  AvatarMapping mapping;
  mapping.lips2.offset = 0.4;
  mapping.head_translation = 0.0;
  std::ofstream(dir / "m.json") << MappingToJson(mapping);
  const AvatarMapping back = LoadMapping(dir / "m.json");
  EXPECT_DOUBLE_EQ(back.lips2.offset, 0.4);
  EXPECT_DOUBLE_EQ(back.head_translation, 0.0);
  EXPECT_DOUBLE_EQ(back.jaw1.gain, mapping.jaw1.gain);
  std::ofstream(dir / "bad.json")
      << R"({"format": "avpuppet-avatar-mapping", "jaw1": {"gian": 2}})";
  EXPECT_NE(
      testing::ErrorOf([&] { LoadMapping(dir / "bad.json"); }).find("unknown field jaw1.gian"),
      std::string::npos);
}

}  // namespace
}  // namespace avp::avatar
