// The closed-rest rule on real data: GRID s1 clips, each tracked and calibrated on itself as
// `avpuppet puppet CLIP` does (pipeline::ParamsForInput, no model given), then mapped to the
// face state. Against the speaker's own tracked inner lips and the .align word alignments:
// - in the leading silence ("sil"), where the speaker's lips are shut, the mapped lips meet
//   (mouthClose == jawOpen) on most frames;
// - at b/p/m words (closure_eval's bilabial words, from one frame before the acoustic start to
//   the word's end) in which the speaker's lips close, the mapped lips close too;
// - the double blink of bbaf2n (lids shut at frames 43-44 and 50-53, appearance/testdata) peaks
//   near 1 with the landmark rule (the upper lid), and nothing else in the clip reads as a blink;
// - on d18 a broad smile squints the eyes and does not shut them;
// - driving the ICT face through its landmark retargeting, the lips meet in the leading silence
//   where the speaker's are shut.
// "Before" is today's mapping to the built-in head (controls.h), closed when the posed head's
// lip gap is under 1.5 mm (head_test's bilabial tolerance). The speaker's lips are closed as
// eval-closures says (closure_eval.h): the observed head-frame inner-lip opening under the clip's
// 2nd percentile plus a quarter of its 2nd-98th percentile range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/avatar/landmark_retarget.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/eval/closure_eval.h"
#include "avpuppet/io/grid_align.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::avatar {
namespace {

namespace fs = std::filesystem;
using articulatory::ParamsRecord;
using B = Blendshape;

constexpr double kSpeakerClosedFraction = 0.25;
constexpr double kBuiltinClosedMm = 1.5;
constexpr double kMeetTolerance = 0.02;  // mouthClose within this of jawOpen

bool LipsMeet(const FaceState& s) { return s[B::kMouthClose] >= s[B::kJawOpen] - kMeetTolerance; }

// Each frame's observed head-frame inner-lip opening (a large value without a face), and the
// level under which closure_eval's per-speaker rule calls the lips closed: the clip's 2nd
// percentile plus a quarter of its 2nd-98th percentile range.
struct SpeakerOpening {
  std::vector<double> opening;
  double closed = 0.0;
};
SpeakerOpening SpeakerOpeningOf(const std::vector<ParamsRecord>& track) {
  SpeakerOpening out{std::vector<double>(track.size(), 1e9), 0.0};
  std::vector<double> all;
  for (std::size_t i = 0; i < track.size(); ++i)
    if (track[i].success) {
      out.opening[i] = articulatory::InnerLipOpening(
          articulatory::ToHeadFrame(track[i].landmarks, track[i].head_to_image));
      all.push_back(out.opening[i]);
    }
  const double low = Percentile(all, 2);
  out.closed = low + kSpeakerClosedFraction * (Percentile(all, 98) - low);
  return out;
}

struct Tally {
  int silence_frames = 0, silence_after = 0, silence_before = 0, silence_speaker = 0;
  int silence_closed_after = 0, silence_closed_before = 0;  // where the speaker's are closed
  int bilabial_speaker = 0, bilabial_after = 0, bilabial_before = 0, bilabial_builtin = 0;
  int other_words = 0, other_after = 0, other_speaker = 0;
};

TEST(ClosedRest, GridS1SilencesAndBilabialsCloseTheLipsAndBlinksReachOne) {
  const auto data = FindDataDir();
  if (!data || !fs::exists(*data / "grid/s1/bbaf2n.mpg"))
    GTEST_SKIP() << "GRID s1 not found (set AVP_DATA_DIR or put ../shared/data beside the source)";
  std::vector<fs::path> clips;
  for (const auto& e : fs::directory_iterator(*data / "grid/s1"))
    if (e.path().extension() == ".mpg" &&
        fs::exists(fs::path(e.path()).replace_extension(".align")))
      clips.push_back(e.path());
  std::sort(clips.begin(), clips.end());
  clips.resize(std::min<std::size_t>(clips.size(), 10));
  ASSERT_GE(clips.size(), 10u);

  auto tracker = tracking::CreateFaceTracker({});
  Head head;
  Tally t;
  for (const fs::path& clip : clips) {
    const pipeline::ParamsTrack params = pipeline::ParamsForInput(clip.string(), {}, tracker.get());
    const std::vector<ParamsRecord>& track = params.track;
    const std::vector<FaceState> states =
        FaceStatesForTrack(track, {}, {}, LipAperture::FromModel(params.model));
    const std::vector<AvatarControls> before = ControlsForTrack(track, {});
    const auto [opening, speaker_closed] = SpeakerOpeningOf(track);
    const auto closed_before = [&](std::size_t i) {
      return head.Measure(before[i]).lip_gap_mm < kBuiltinClosedMm;
    };
    const auto closed_builtin = [&](std::size_t i) {
      return head.Measure(BuiltinHeadControls(states[i])).lip_gap_mm < kBuiltinClosedMm;
    };
    const double fps = track.size() > 1 ? 1.0 / (track[1].timestamp_s - track[0].timestamp_s) : 25;
    const auto frame_at = [&](double s) {
      return std::clamp<long>(std::lround(s * fps), 0, long(track.size()));
    };
    const std::vector<io::AlignedWord> words =
        io::ReadGridAlign(fs::path(clip).replace_extension(".align"));
    for (std::size_t w = 0; w < words.size(); ++w) {
      const auto cls = eval::ClassifyGridWord(words[w].word);
      if (w == 0 && cls == eval::LabialClass::kSilence) {
        for (long i = 0; i < frame_at(words[w].end_s); ++i) {
          if (!track[std::size_t(i)].success) continue;
          ++t.silence_frames;
          t.silence_after += LipsMeet(states[std::size_t(i)]);
          t.silence_before += closed_before(std::size_t(i));
          if (opening[std::size_t(i)] < speaker_closed) {
            ++t.silence_speaker;
            t.silence_closed_after += LipsMeet(states[std::size_t(i)]);
            t.silence_closed_before += closed_before(std::size_t(i));
          }
        }
      } else if (cls == eval::LabialClass::kBilabial || cls == eval::LabialClass::kOther) {
        const bool bilabial = cls == eval::LabialClass::kBilabial;
        const long from = frame_at(words[w].start_s) - (bilabial ? 1 : -1);
        const long to = frame_at(words[w].end_s) - (bilabial ? 0 : 1);
        bool speaker = false, after = false, was = false, builtin = false;
        for (long i = std::max(0L, from); i < to; ++i) {
          if (!track[std::size_t(i)].success) continue;
          speaker |= opening[std::size_t(i)] < speaker_closed;
          after |= LipsMeet(states[std::size_t(i)]);
          was |= closed_before(std::size_t(i));
          builtin |= closed_builtin(std::size_t(i));
        }
        if (bilabial && speaker) {
          ++t.bilabial_speaker;
          t.bilabial_after += after;
          t.bilabial_before += was;
          t.bilabial_builtin += builtin;
        } else if (!bilabial) {
          ++t.other_words;
          t.other_after += after;
          t.other_speaker += speaker;
        }
      }
    }

    if (clip.stem() == "bbaf2n") {
      // Blinks: the lids shut at 43-44 and 50-53.
      double peak1 = 0, peak2 = 0, outside = 0, peak_before = 0;
      for (std::size_t i = 0; i < states.size(); ++i) {
        const double blink = (states[i][B::kEyeBlinkLeft] + states[i][B::kEyeBlinkRight]) / 2;
        if (i >= 42 && i <= 46) peak1 = std::max(peak1, blink);
        if (i >= 49 && i <= 55) peak2 = std::max(peak2, blink);
        if (i < 41 || i > 63) outside = std::max(outside, blink);
        if (track[i].success)
          peak_before = std::max(peak_before, (track[i].eyelid.left + track[i].eyelid.right) / 2);
      }
      std::printf(
          "bbaf2n blink: eyeBlink peaks %.2f (frames 42-46) and %.2f (49-55), at most %.2f "
          "outside 41-63; before (the landmark eyelid estimate) peak %.2f\n",
          peak1, peak2, outside, peak_before);
      EXPECT_GT(peak1, 0.9);
      EXPECT_GT(peak2, 0.9);
      EXPECT_LT(outside, 0.3);
    }
  }
  const auto share = [](int a, int b) { return b ? double(a) / b : 0.0; };
  std::printf(
      "%zu GRID s1 clips, calibrated on themselves:\n"
      "  leading silence: %d frames, speaker's lips closed on %.2f; mapped lips meet on %.2f "
      "(today's built-in mapping: %.2f); where the speaker's are closed (%d frames) %.2f "
      "(today's %.2f)\n"
      "  b/p/m words where the speaker's lips close: %d; mapped lips close in %.2f (built-in "
      "head from the face state %.2f; today's mapping %.2f)\n"
      "  other words: %d; mapped lips close in %.2f (the speaker's in %.2f)\n",
      clips.size(), t.silence_frames, share(t.silence_speaker, t.silence_frames),
      share(t.silence_after, t.silence_frames), share(t.silence_before, t.silence_frames),
      t.silence_speaker, share(t.silence_closed_after, t.silence_speaker),
      share(t.silence_closed_before, t.silence_speaker), t.bilabial_speaker,
      share(t.bilabial_after, t.bilabial_speaker), share(t.bilabial_builtin, t.bilabial_speaker),
      share(t.bilabial_before, t.bilabial_speaker), t.other_words,
      share(t.other_after, t.other_words), share(t.other_speaker, t.other_words));
  // Where the speaker's lips are shut in the silence the avatar's meet; over the whole silence
  // (the speaker opens before speaking) most frames do.
  EXPECT_GE(share(t.silence_closed_after, t.silence_speaker), 0.9);
  EXPECT_GE(share(t.silence_after, t.silence_frames), 0.5);
  EXPECT_GE(share(t.bilabial_after, t.bilabial_speaker), 0.9);
  EXPECT_GE(t.bilabial_speaker, 10);
  EXPECT_LE(share(t.other_after, t.other_words), share(t.other_speaker, t.other_words) + 0.15);
}

// d18 (talking_heads, silent): two blinks (lids shut at frames 94-97 and 186-187) and a broad
// open smile (frames 120-150) in which the cheeks push the lower lids up. The eye aspect ratio
// read the smile as a third of a blink and shut the avatar's eyes; the upper lid does not.
// The landmark retargeting (the ICT face's default) solves the mouth's blendshapes by least
// squares, which left mouthClose short of jawOpen in silences (bbaf2n: jawOpen 0.12-0.19 with
// mouthClose 0.06-0.12 once the lips were painted and a sliver of teeth showed); within the
// retargeting's dead zone the lips now meet over whatever the jaw does (48 of the 62 frames below;
// 59 once the pixels between the lips count too, mouth_interior).
TEST(ClosedRest, RetargetedIctLipsMeetInTheLeadingSilence) {
  const auto data = FindDataDir();
  const fs::path glb = data ? *data / "avatars/ict-face/ict-face.glb" : fs::path();
  if (!data || !fs::exists(*data / "grid/s1/bbaf2n.mpg") || !fs::exists(glb))
    GTEST_SKIP() << "GRID s1 or the ICT face not found (set AVP_DATA_DIR)";
  const std::unique_ptr<GltfAvatar> ict = GltfAvatar::Load(glb);
  std::optional<AvatarLandmarkBasis> basis = AvatarLandmarkBasis::Measure(*ict);
  ASSERT_TRUE(basis.has_value());
  const LandmarkRetarget retarget(std::move(*basis));
  auto tracker = tracking::CreateFaceTracker({});
  int shut = 0, meet = 0;
  double gap = 0;
  for (const char* name : {"bbaf2n", "bbal6n", "bbaz4n", "bbbm1s", "bbbs5s"}) {
    const fs::path clip = *data / "grid/s1" / (std::string(name) + ".mpg");
    const pipeline::ParamsTrack params = pipeline::ParamsForInput(clip.string(), {}, tracker.get());
    const std::vector<ParamsRecord>& track = params.track;
    const std::vector<FaceState> states =
        FaceStatesForTrack(track, {}, {}, LipAperture::FromModel(params.model), &retarget);
    const auto [opening, speaker_closed] = SpeakerOpeningOf(track);
    const std::vector<io::AlignedWord> words =
        io::ReadGridAlign(fs::path(clip).replace_extension(".align"));
    ASSERT_EQ(words.front().word, "sil") << name;
    for (std::size_t i = 0; i < track.size() && i < std::size_t(words.front().end_s * 25); ++i) {
      if (!track[i].success || opening[i] >= speaker_closed) continue;
      ++shut;
      meet += LipsMeet(states[i]);
      gap += states[i][B::kJawOpen] - states[i][B::kMouthClose];
    }
  }
  std::printf(
      "ICT retargeted, leading silences: the speaker's lips shut on %d frames, the "
      "avatar's meet on %d; mean jawOpen - mouthClose %.3f\n",
      shut, meet, shut ? gap / shut : 0.0);
  // Without the rule 22 of 62 met (mean gap 0.041); with it 48 (0.017), and with the pixels too 59
  // (0.003). The speaker's lips are shut here by
  // eval-closures' looser criterion; the rest lie beyond the retargeting's dead zone.
  ASSERT_GE(shut, 30);
  EXPECT_GE(meet, 0.7 * shut);
  EXPECT_LT(gap / shut, 0.025);
}

TEST(ClosedRest, BlinksShutTheEyesAndSmilesOnlySquintThem) {
  const auto data = FindDataDir();
  if (!data || !fs::exists(*data / "talking_heads/d18.mp4"))
    GTEST_SKIP() << "talking_heads/d18.mp4 not found (set AVP_DATA_DIR)";
  auto tracker = tracking::CreateFaceTracker({});
  const pipeline::ParamsTrack params =
      pipeline::ParamsForInput((*data / "talking_heads/d18.mp4").string(), {}, tracker.get());
  const std::vector<FaceState> states =
      FaceStatesForTrack(params.track, {}, {}, LipAperture::FromModel(params.model));
  ASSERT_GT(states.size(), 200u);
  const auto both = [&](std::size_t i, B left, B right) {
    return (states[i][left] + states[i][right]) / 2;
  };
  double blink1 = 0, blink2 = 0, smile_blink = 0, smile_squint = 0, open_blink = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const double blink = both(i, B::kEyeBlinkLeft, B::kEyeBlinkRight);
    if (i >= 93 && i <= 98) blink1 = std::max(blink1, blink);
    if (i >= 184 && i <= 189) blink2 = std::max(blink2, blink);
    if (i >= 120 && i <= 150) {
      smile_blink = std::max(smile_blink, blink);
      smile_squint += both(i, B::kEyeSquintLeft, B::kEyeSquintRight) / 31.0;
    }
    if ((i >= 10 && i <= 85) || (i >= 105 && i <= 175) || (i >= 195))
      open_blink = std::max(open_blink, blink);
  }
  std::printf(
      "d18: eyeBlink peaks %.2f and %.2f at the blinks, at most %.2f in the smile (mean "
      "eyeSquint %.2f there), at most %.2f elsewhere\n",
      blink1, blink2, smile_blink, smile_squint, open_blink);
  EXPECT_GE(blink1, 0.9);
  EXPECT_GE(blink2, 0.9);
  EXPECT_LT(smile_blink, 0.2);
  EXPECT_LT(open_blink, 0.2);
  EXPECT_GT(smile_squint, 0.4);
}

}  // namespace
}  // namespace avp::avatar
