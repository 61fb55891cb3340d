#include "avpuppet/avatar/face_mapping.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::avatar {
namespace {

using articulatory::ParamsRecord;
using B = Blendshape;

// Opening = 3 + jaw1 - lips2 (head-frame %).
LipAperture TestAperture() {
  LipAperture a;
  a.at_mean = 3.0;
  a.gradient[articulatory::kJaw1] = 1.0;
  a.gradient[articulatory::kLips2] = -1.0;
  return a;
}

std::vector<ParamsRecord> SpeechTrack(int frames) {
  std::vector<ParamsRecord> track(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    ParamsRecord& r = track[static_cast<std::size_t>(i)];
    r.frame = i;
    r.timestamp_s = i / 25.0;
    r.success = true;
    r.pose.tz_mm = 600.0 + i;
    r.parameters = {1.5 * std::sin(i * 0.3), 0.5 * std::cos(i * 0.2), 0.8 * std::sin(i * 0.11), 0.3,
                    0.5 * std::sin(i * 0.05)};
  }
  return track;
}

bool LipsMeet(const FaceState& s) { return s[B::kMouthClose] >= s[B::kJawOpen] - 1e-9; }

TEST(FaceMapping, TheSpeakersClosedLevelGivesLipsThatMeet) {
  const std::vector<ParamsRecord> track = SpeechTrack(200);
  const LipAperture aperture = TestAperture();
  const FaceMapping mapping;
  const RestCalibration rest = CalibrateRest(track, aperture, mapping);
  const std::vector<FaceState> states = FaceStatesForTrack(track, mapping, {}, aperture);
  int closed = 0, low = 0;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const double a = aperture.Of(track[i].parameters);
    const double relative =
        (a - rest.closed_aperture) / (rest.open_aperture - rest.closed_aperture);
    if (relative <= mapping.dead_zone) {
      ++low;
      closed += LipsMeet(states[i]);
    } else if (states[i][B::kJawOpen] > 0) {
      EXPECT_LT(states[i][B::kMouthClose], states[i][B::kJawOpen]) << i;
    }
    EXPECT_GE(states[i][B::kJawOpen], 0.0);
    EXPECT_LE(states[i][B::kMouthClose], states[i][B::kJawOpen] + 1e-12);
  }
  EXPECT_GE(low, 10);  // at least the 5 % below the closed level, and the dead zone
  EXPECT_EQ(closed, low);
  // Wide open: the lips apart, mouthClose 0.
  std::size_t widest = 0;
  for (std::size_t i = 0; i < track.size(); ++i)
    if (aperture.Of(track[i].parameters) > aperture.Of(track[widest].parameters)) widest = i;
  EXPECT_DOUBLE_EQ(states[widest][B::kMouthClose], 0.0);
  EXPECT_GT(states[widest][B::kJawOpen], 0.1);
}

TEST(FaceMapping, ParametersGoToTheirBlendshapes) {
  std::vector<ParamsRecord> track = SpeechTrack(60);
  ParamsRecord& r = track[10];
  r.parameters = {2.0, 2.0, -1.0, 2.0, 2.0};  // open, rounded, upper lip raised, brows up
  ParamsRecord& q = track[20];
  q.parameters = {0.0, -2.0, 0.0, -2.0, -2.0};
  const std::vector<FaceState> s = FaceStatesForTrack(track, {}, {}, TestAperture());
  EXPECT_GT(s[10][B::kMouthPucker], 0.3);
  EXPECT_GT(s[10][B::kMouthFunnel], 0.1);
  EXPECT_EQ(s[10][B::kMouthStretchLeft], 0.0);
  EXPECT_GT(s[10][B::kMouthUpperUpLeft], 0.3);
  EXPECT_EQ(s[10][B::kMouthUpperUpLeft], s[10][B::kMouthUpperUpRight]);
  EXPECT_GT(s[10][B::kBrowInnerUp], 0.3);
  EXPECT_GT(s[10][B::kBrowOuterUpRight], 0.3);
  EXPECT_EQ(s[10][B::kBrowDownLeft], 0.0);
  EXPECT_GT(s[20][B::kMouthStretchRight], 0.3);
  EXPECT_EQ(s[20][B::kMouthPucker], 0.0);
  EXPECT_GT(s[20][B::kMouthRollUpper], 0.1);
  EXPECT_GT(s[20][B::kBrowDownRight], 0.3);
  EXPECT_EQ(s[20][B::kBrowInnerUp], 0.0);
  for (const FaceState& f : s)
    for (double w : f.blendshapes) EXPECT_TRUE(w >= 0.0 && w <= 1.0);
}

TEST(FaceMapping, TongueEyelidsAndHeadGoAcross) {
  std::vector<ParamsRecord> track = SpeechTrack(3);
  track[0].eyelid = {0.2, 0.7};
  track[0].tongue = {0.5, 1.0, -1.0, 0.5, -0.5};
  track[1].success = false;
  track[2].eyelid = {ParamsRecord::kUnknown, 0.1};
  track[2].pose.ry_rad = 0.2;
  const std::vector<FaceState> s = FaceStatesForTrack(track, {}, {}, TestAperture());
  EXPECT_DOUBLE_EQ(s[0][B::kEyeBlinkLeft], 0.2);  // no landmarks: the record's eyelids
  EXPECT_DOUBLE_EQ(s[0][B::kEyeBlinkRight], 0.7);
  EXPECT_DOUBLE_EQ(s[0].tongue.tb, 1.0);
  EXPECT_DOUBLE_EQ(s[0].tongue.jh, track[0].parameters[articulatory::kJaw1]);
  EXPECT_EQ(s[1], s[0]);                          // a frame without a face holds the last state
  EXPECT_DOUBLE_EQ(s[2][B::kEyeBlinkLeft], 0.2);  // held
  EXPECT_DOUBLE_EQ(s[2].tongue.td, -1.0);         // held
  EXPECT_DOUBLE_EQ(s[2].head.ry, 0.2);
  EXPECT_NEAR(s[2].head.tz, 2.0 - 1.0, 1e-9);  // about the mean of 600 and 602
}

// Eye landmarks 30 px wide whose upper and lower lids stand `upper` and `lower` eye widths
// above and below the corner line (appearance::LidHeights).
Shape68 Eyes(double upper, double lower) {
  Shape68 s;
  for (int first : {landmark::kRightEyeFirst, landmark::kLeftEyeFirst}) {
    const double x0 = first == landmark::kRightEyeFirst ? 100 : 200;
    s[first] = {x0, 100};
    s[first + 3] = {x0 + 30, 100};
    s[first + 1] = {x0 + 10, 100 - 30 * upper};
    s[first + 2] = {x0 + 20, 100 - 30 * upper};
    s[first + 4] = {x0 + 20, 100 + 30 * lower};
    s[first + 5] = {x0 + 10, 100 + 30 * lower};
  }
  // Lips and the rest where ToHeadFrame can take them.
  for (int i = 48; i < 68; ++i) s[i] = {150, 200};
  return s;
}

TEST(FaceMapping, AFullLandmarkBlinkReachesOneAndASmileOnlySquints) {
  // Open eyes: upper lid 0.2, lower 0.1 eye widths from the corner line. Blinks bring the upper
  // lid down to 0.05 (closure 0.75: the tracker's points stop short of the line) and the lower
  // up a little; a smile (frames 50-59) pushes the lower lid up to 0.05 and lowers the upper
  // lid to 0.16 (closure 0.2), which the eye aspect ratio would read as 30 % of a blink.
  std::vector<ParamsRecord> track = SpeechTrack(100);
  for (std::size_t i = 0; i < track.size(); ++i) {
    ParamsRecord& r = track[i];
    r.has_landmarks = true;
    r.head_to_image = {1.0, 0.0, 0.0, 0.0};
    const bool blink = (i >= 30 && i < 33) || (i >= 70 && i < 73);
    const bool peak = i == 31 || i == 71;
    const bool smile = i >= 50 && i < 60;
    r.landmarks = peak    ? Eyes(0.05, 0.09)
                  : blink ? Eyes(0.1, 0.1)
                  : smile ? Eyes(0.16, 0.05)
                          : Eyes(0.2, 0.1);
    r.eyelid = {0.5, 0.5};  // the landmark estimate would have said half
  }
  const std::vector<FaceState> s = FaceStatesForTrack(track, {}, {}, TestAperture());
  EXPECT_NEAR(s[31][B::kEyeBlinkLeft], 1.0, 1e-9);
  EXPECT_NEAR(s[71][B::kEyeBlinkRight], 1.0, 1e-9);
  EXPECT_GT(s[30][B::kEyeBlinkLeft], 0.5);
  EXPECT_EQ(s[40][B::kEyeBlinkLeft], 0.0);
  EXPECT_EQ(s[40][B::kEyeSquintLeft], 0.0);
  // The smile: a squint (lower lid closure 0.5), no blink.
  EXPECT_EQ(s[55][B::kEyeBlinkLeft], 0.0);
  EXPECT_NEAR(s[55][B::kEyeSquintRight], (0.5 - 0.2) / (0.6 - 0.2), 1e-9);
  // With an appearance model the record's eyelids win.
  FaceMapping from_record;
  from_record.eyelids = EyelidSource::kRecord;
  EXPECT_DOUBLE_EQ(FaceStatesForTrack(track, from_record, {}, TestAperture())[31][B::kEyeBlinkLeft],
                   0.5);
}

// The eyelids, tongue and head rotation are manipulated on the face states: frozen at the
// track's mean, scaled about it, delayed either way.
TEST(FaceStatesForTrack, EyelidsTongueAndHeadRotationAreManipulatedToo) {
  std::vector<ParamsRecord> track = SpeechTrack(60);
  for (std::size_t i = 0; i < track.size(); ++i) {
    track[i].tongue.tb = i % 10 < 5 ? 1.0 : -1.0;
    track[i].pose.ry_rad = 0.01 * static_cast<double>(i);
    track[i].eyelid = {i == 30 ? 1.0 : 0.0, i == 30 ? 1.0 : 0.0};
  }
  FaceMapping from_record;
  from_record.eyelids = EyelidSource::kRecord;
  const std::vector<FaceState> plain = FaceStatesForTrack(track, from_record, {}, TestAperture());
  ASSERT_NEAR(plain[30][B::kEyeBlinkLeft], 1.0, 1e-9);
  Manipulations m;
  AddFreeze(m, "eyelids");
  AddScale(m, "head_rotation=0.5");
  AddDelay(m, "tongue=-80ms");
  const std::vector<FaceState> s = FaceStatesForTrack(track, from_record, m, TestAperture());
  double mean_ry = 0.0;
  for (const FaceState& f : plain) mean_ry += f.head.ry / static_cast<double>(plain.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(s[i][B::kEyeBlinkLeft], 1.0 / 60.0, 1e-9) << i;  // the mean blink
    EXPECT_NEAR(s[i].head.ry, mean_ry + 0.5 * (plain[i].head.ry - mean_ry), 1e-12) << i;
    EXPECT_DOUBLE_EQ(s[i].tongue.tb, plain[std::min(i + 2, s.size() - 1)].tongue.tb) << i;
    EXPECT_DOUBLE_EQ(s[i][B::kJawOpen], plain[i][B::kJawOpen]) << i;  // untouched
  }
}

// DrivenTrack reports, in the track's columns, what FaceStatesForTrack drove the avatar with:
// the parameters manipulated, and the eyelids, tongue and head rotation as the face states'.
TEST(DrivenTrack, IsWhatTheFaceStatesWereDrivenWith) {
  std::vector<ParamsRecord> track = SpeechTrack(60);
  for (std::size_t i = 0; i < track.size(); ++i) {
    track[i].tongue = {track[i].parameters[articulatory::kJaw1], i % 10 < 5 ? 1.0 : -1.0, 0.2, 0.0,
                       0.1 * static_cast<double>(i % 7)};
    track[i].pose.ry_rad = 0.01 * static_cast<double>(i);
    track[i].eyelid = {i == 30 ? 1.0 : 0.0, i == 31 ? 0.5 : 0.0};
  }
  track[7].success = false;
  // No manipulations: the track itself.
  const std::vector<ParamsRecord> same = DrivenTrack(track, {});
  for (std::size_t i = 0; i < track.size(); ++i) {
    EXPECT_EQ(same[i].parameters, track[i].parameters) << i;
    EXPECT_EQ(same[i].tongue, track[i].tongue) << i;
    EXPECT_EQ(same[i].eyelid, track[i].eyelid) << i;
    EXPECT_EQ(same[i].pose.ry_rad, track[i].pose.ry_rad) << i;
  }
  Manipulations m;
  AddDelay(m, "jaw1=80ms");
  AddScale(m, "lips2=0.5");
  AddScale(m, "head_rotation=0.5");
  AddDelay(m, "tongue=-40ms");
  AddFreeze(m, "eyelids");
  const std::vector<ParamsRecord> driven = DrivenTrack(track, m);
  FaceMapping from_record;
  from_record.eyelids = EyelidSource::kRecord;
  const std::vector<FaceState> states = FaceStatesForTrack(track, from_record, m, TestAperture());
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (!track[i].success) continue;
    const ParamsRecord& d = driven[i];
    // jaw1 two frames late (frame 7 has no face: from 9 on the last face at or before i - 2).
    const std::size_t from = i < 2 ? 0 : (i - 2 == 7 ? 6 : i - 2);
    EXPECT_DOUBLE_EQ(d.parameters[articulatory::kJaw1], track[from].parameters[articulatory::kJaw1])
        << i;
    EXPECT_DOUBLE_EQ(d.tongue.jh, d.parameters[articulatory::kJaw1]) << i;
    EXPECT_DOUBLE_EQ(d.parameters[articulatory::kLips2],
                     0.5 * track[i].parameters[articulatory::kLips2])
        << i;
    EXPECT_EQ(d.parameters[articulatory::kLips1], track[i].parameters[articulatory::kLips1]) << i;
    // The face states' head rotation and tongue are these; their lids these closures.
    EXPECT_NEAR(states[i].head.ry, d.pose.ry_rad, 1e-12) << i;
    EXPECT_NEAR(states[i].tongue.tb, d.tongue.tb, 1e-12) << i;
    EXPECT_NEAR(states[i].tongue.tth, d.tongue.tth, 1e-12) << i;
    EXPECT_NEAR(states[i][B::kEyeBlinkLeft], d.eyelid.left, 1e-12) << i;
    EXPECT_NEAR(states[i][B::kEyeBlinkRight], d.eyelid.right, 1e-12) << i;
    EXPECT_EQ(d.pose.tz_mm, track[i].pose.tz_mm) << i;  // no manipulation moves the head
  }
}

TEST(FaceStateStream, StartsFromThePriorAndCalibratesAsFramesArrive) {
  std::vector<ParamsRecord> track = SpeechTrack(120);
  track[40].success = false;
  Manipulations m;
  AddDelay(m, "jaw1=80ms");
  AddFreeze(m, "lips1");
  std::vector<ParamsRecord> manipulated = track;
  Manipulate(manipulated, m);
  FaceMapping mapping;
  mapping.min_calibration_frames = 50;
  mapping.recalibrate_every = 1000;
  FaceStateStream stream(mapping, m, TestAperture());
  EXPECT_FALSE(stream.rest().from_track);
  EXPECT_DOUBLE_EQ(stream.rest().closed_aperture, 0.0);
  std::vector<FaceState> streamed;
  for (const ParamsRecord& r : track) streamed.push_back(stream.Next(r));
  EXPECT_TRUE(stream.rest().from_track);
  // After calibration the stream maps as the batch does with the same levels.
  std::vector<ParamsRecord> first(track.begin(), track.begin() + 51);
  first.erase(first.begin() + 40);
  std::vector<articulatory::Parameters> first_parameters;
  for (std::size_t i = 0; i < 51; ++i)
    if (i != 40) first_parameters.push_back(manipulated[i].parameters);
  const RestCalibration rest = CalibrateRest(first, TestAperture(), mapping, first_parameters);
  EXPECT_DOUBLE_EQ(stream.rest().closed_aperture, rest.closed_aperture);
  for (std::size_t i = 60; i < track.size(); ++i) {
    const FaceState expected =
        MapFaceState(track[i], manipulated[i].parameters, mapping, rest, {}, {});
    EXPECT_DOUBLE_EQ(streamed[i][B::kJawOpen], expected[B::kJawOpen]) << i;
    EXPECT_DOUBLE_EQ(streamed[i][B::kMouthClose], expected[B::kMouthClose]) << i;
    EXPECT_DOUBLE_EQ(streamed[i][B::kMouthPucker], 0.0) << i;  // frozen lips1
  }
  EXPECT_EQ(streamed[40], streamed[39]);
}

// A restart (a new model) forgets the faces so far: the rest is the prior again, and the next
// calibration is from the faces after it alone; a bounded history keeps the latest faces.
TEST(FaceStateStream, ARestartCalibratesFromTheFacesAfterItAndTheHistoryIsBounded) {
  const std::vector<ParamsRecord> track = SpeechTrack(160);
  FaceMapping mapping;
  mapping.min_calibration_frames = 50;
  mapping.recalibrate_every = 10;
  FaceStateStream stream(mapping, {}, TestAperture(), nullptr, /*history=*/60);
  for (std::size_t i = 0; i < 80; ++i) stream.Next(track[i]);
  EXPECT_TRUE(stream.rest().from_track);
  stream.Restart(TestAperture());
  EXPECT_FALSE(stream.rest().from_track);
  EXPECT_DOUBLE_EQ(stream.rest().closed_jaw1, PriorRest(TestAperture(), mapping).closed_jaw1);
  for (std::size_t i = 80; i < 129; ++i) stream.Next(track[i]);
  EXPECT_FALSE(stream.rest().from_track);  // 49 faces since the restart
  stream.Next(track[129]);
  const std::vector<ParamsRecord> after(track.begin() + 80, track.begin() + 130);
  EXPECT_DOUBLE_EQ(stream.rest().closed_aperture,
                   CalibrateRest(after, TestAperture(), mapping).closed_aperture);
  // 30 faces later the calibration is from the latest 60 only.
  for (std::size_t i = 130; i < 160; ++i) stream.Next(track[i]);
  const std::vector<ParamsRecord> latest(track.begin() + 100, track.end());
  EXPECT_DOUBLE_EQ(stream.rest().closed_aperture,
                   CalibrateRest(latest, TestAperture(), mapping).closed_aperture);
  EXPECT_DOUBLE_EQ(stream.rest().closed_jaw1,
                   CalibrateRest(latest, TestAperture(), mapping).closed_jaw1);
}

TEST(FaceMapping, FileSectionRoundTripOldFilesAndErrors) {
  testing::TempDir dir;
  // An old mapping file (no face_state) still loads both ways, with the defaults.
  std::ofstream(dir / "old.json") << MappingToJson({});
  EXPECT_DOUBLE_EQ(LoadFaceMapping(dir / "old.json").dead_zone, FaceMapping{}.dead_zone);
  FaceMapping mapping;
  mapping.jaw_open.gain = 0.2;
  mapping.dead_zone = 0.2;
  mapping.eyelids = EyelidSource::kRecord;
  AvatarMapping controls;
  controls.jaw1.gain = 3.0;
  std::ofstream(dir / "m.json") << MappingFileJson(controls, mapping);
  const FaceMapping back = LoadFaceMapping(dir / "m.json");
  EXPECT_DOUBLE_EQ(back.jaw_open.gain, 0.2);
  EXPECT_DOUBLE_EQ(back.dead_zone, 0.2);
  EXPECT_EQ(back.eyelids, EyelidSource::kRecord);
  EXPECT_DOUBLE_EQ(LoadMapping(dir / "m.json").jaw1.gain, 3.0);
  std::ofstream(dir / "bad.json")
      << R"({"format": "avpuppet-avatar-mapping", "face_state": {"jaw_open": {"gian": 2}}})";
  EXPECT_NE(testing::ErrorOf([&] {
              LoadFaceMapping(dir / "bad.json");
            }).find("unknown field face_state.jaw_open.gian"),
            std::string::npos);
  std::ofstream(dir / "zone.json")
      << R"({"format": "avpuppet-avatar-mapping", "face_state": {"dead_zone": 1.5}})";
  EXPECT_NE(testing::ErrorOf([&] { LoadFaceMapping(dir / "zone.json"); }).find("dead_zone"),
            std::string::npos);
  // A number JSON cannot hold: the error names the file, for both readers of a mapping.
  std::ofstream(dir / "huge.json")
      << R"({"format": "avpuppet-avatar-mapping", "face_state": {"dead_zone": 1e400}})";
  for (const std::string& error : {testing::ErrorOf([&] { LoadFaceMapping(dir / "huge.json"); }),
                                   testing::ErrorOf([&] { LoadMapping(dir / "huge.json"); })}) {
    EXPECT_NE(error.find("huge.json"), std::string::npos) << error;
    EXPECT_NE(error.find("not valid JSON"), std::string::npos) << error;
  }
}

TEST(BuiltinHeadControls, ClosedLipsOpenJawAndTheRest) {
  FaceState s;
  s[B::kJawOpen] = 0.5;
  s[B::kMouthClose] = 0.5;
  AvatarControls c = BuiltinHeadControls(s);
  EXPECT_DOUBLE_EQ(c.jaw_deg, 10.0);  // the most at which the built-in head's lips meet
  EXPECT_DOUBLE_EQ(c.lip_closing, 1.0);
  s[B::kMouthClose] = 0.0;
  s[B::kMouthPucker] = 0.5;
  s[B::kMouthUpperUpLeft] = s[B::kMouthUpperUpRight] = 0.4;
  s[B::kBrowDownLeft] = s[B::kBrowDownRight] = 0.5;
  s[B::kEyeBlinkLeft] = 1.0;
  s.tongue = {0.3, 1.0, 0.0, 0.0, 0.0};
  s.head.ry = 0.1;
  c = BuiltinHeadControls(s);
  EXPECT_DOUBLE_EQ(c.jaw_deg, 14.0);
  EXPECT_DOUBLE_EQ(c.lip_closing, 0.0);
  EXPECT_GT(c.lip_rounding, 0.5);
  EXPECT_DOUBLE_EQ(c.upper_lip_raise, 2.0);
  EXPECT_LT(c.brow_raise, 0.0);
  EXPECT_DOUBLE_EQ(c.eyelid.left, 1.0);
  EXPECT_DOUBLE_EQ(c.tongue.tb, 1.0);
  EXPECT_DOUBLE_EQ(c.head.ry, 0.1);
  // The built-in head's lips meet for a closed face state (as near as its own test asks).
  Head head;
  FaceState closed;
  closed[B::kJawOpen] = closed[B::kMouthClose] = 0.8;  // a wide jaw: held where the lips can meet
  EXPECT_LT(head.Measure(BuiltinHeadControls(closed)).lip_gap_mm, 1.5);
  FaceState open;
  open[B::kJawOpen] = 0.3;
  EXPECT_GT(head.Measure(BuiltinHeadControls(open)).lip_gap_mm, 3.0);
}

}  // namespace
}  // namespace avp::avatar
