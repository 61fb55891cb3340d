// Segmentation on synthetic recordings with known speech boundaries: a voiced "word" over a
// noise floor, with a click and a breath before it.
#include "avpuppet/stimuli/segmentation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace avp::stimuli {
namespace {

constexpr int kRate = 16000;

// These recordings have a white floor and a voice whose energy lies below 3 kHz, where the
// default pre-emphasis (made for rumble and hum floors, as in GRID) costs about 12 dB of
// contrast; they are segmented without it, as `--pre-emphasis 0` would.
SegmentOptions Flat() {
  SegmentOptions o;
  o.pre_emphasis = 0.0;
  return o;
}

struct Synthetic {
  double floor_db = -55.0;   // noise floor, dB re full scale (RMS)
  double speech_db = -12.0;  // speech RMS
  double onset_s = 0.80, offset_s = 1.55, length_s = 2.4;
  bool click = true;   // 4 ms at 0.3 s, as loud as the speech
  bool breath = true;  // 200 ms of noise at 0.45 s, 30 dB below the speech
  double scale = 1.0;
};

std::vector<float> Make(const Synthetic& s) {
  std::mt19937 engine(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto n = std::size_t(s.length_s * kRate);
  std::vector<float> x(n);
  const double floor = std::pow(10.0, s.floor_db / 20.0);
  const double speech = std::pow(10.0, s.speech_db / 20.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) / kRate;
    double v = floor * gauss(engine);
    if (t >= s.onset_s && t < s.offset_s) {
      // A 120 Hz voice with harmonics up to 3 kHz falling at 3 dB per octave (about unit RMS),
      // a slow syllabic envelope that never falls below 30 %.
      const double env = 0.65 + 0.35 * std::sin(2 * std::numbers::pi * 4.0 * (t - s.onset_s));
      double voice = 0.0;
      for (int h = 1; h <= 25; ++h)
        voice += std::sin(2 * std::numbers::pi * 120.0 * h * t) / std::sqrt(double(h));
      v += speech * env * voice / 2.7;
    }
    if (s.click && t >= 0.300 && t < 0.304) v += speech * 2.0 * gauss(engine);
    if (s.breath && t >= 0.45 && t < 0.65) v += speech * 0.03 * gauss(engine);
    x[i] = float(v * s.scale);
  }
  return x;
}

void ExpectBoundaries(const Synthetic& s, const Segmentation& seg) {
  EXPECT_NEAR(seg.onset_s, s.onset_s, 0.015);
  EXPECT_NEAR(seg.offset_s, s.offset_s, 0.015);
  EXPECT_EQ(seg.groups, 1);
}

TEST(Segmentation, FindsTheWordAndIgnoresClickAndBreath) {
  const Synthetic s;
  const Segmentation seg = SegmentSpeech(Make(s), kRate, Flat());
  ExpectBoundaries(s, seg);
  EXPECT_NEAR(seg.floor_db, s.floor_db, 1.0);
  // With the pre-emphasis the floor is measured on the filtered signal (white noise gains
  // 1 + a^2) and the word is still found.
  const Segmentation emphasised = SegmentSpeech(Make(s), kRate);
  const double a = SegmentOptions{}.pre_emphasis;
  EXPECT_NEAR(emphasised.floor_db, s.floor_db + 10 * std::log10(1 + a * a), 1.0);
  EXPECT_NEAR(emphasised.offset_s, s.offset_s, 0.015);
}

TEST(Segmentation, FollowsTheNoiseFloor) {
  // A noisy recording: the floor 25 dB under the speech instead of 43.
  Synthetic s;
  s.floor_db = -37.0;
  ExpectBoundaries(s, SegmentSpeech(Make(s), kRate, Flat()));
}

TEST(Segmentation, IndependentOfTheRecordingLevel) {
  Synthetic s;
  const Segmentation loud = SegmentSpeech(Make(s), kRate, Flat());
  s.scale = 0.01;  // 40 dB quieter
  const Segmentation quiet = SegmentSpeech(Make(s), kRate, Flat());
  EXPECT_NEAR(quiet.onset_s, loud.onset_s, 1e-9);
  EXPECT_NEAR(quiet.offset_s, loud.offset_s, 1e-9);
  EXPECT_NEAR(quiet.floor_db, loud.floor_db - 40.0, 0.05);
}

TEST(Segmentation, KeepsAShortPauseInsideTheUtterance) {
  // Two words 150 ms apart: one utterance from the first onset to the last offset.
  Synthetic s;
  std::vector<float> x = Make(s);
  const Synthetic floor_only{.onset_s = 10, .offset_s = 10, .click = false, .breath = false};
  const std::vector<float> gap = Make(floor_only);
  for (std::size_t i = std::size_t(1.0 * kRate); i < std::size_t(1.15 * kRate); ++i) x[i] = gap[i];
  const Segmentation seg = SegmentSpeech(x, kRate, Flat());
  ExpectBoundaries(s, seg);
  EXPECT_EQ(seg.regions, 2);
}

TEST(Segmentation, LeavesOutASoundWellApartFromTheUtterance) {
  // A 150 ms noise burst at the word's own level (RMS), 0.6 s after it (a cough, a bump).
  Synthetic s;
  std::vector<float> x = Make(s);
  std::mt19937 engine(11);
  std::normal_distribution<double> gauss(0.0, 0.33 * std::pow(10.0, s.speech_db / 20.0));
  for (std::size_t i = std::size_t(2.15 * kRate); i < std::size_t(2.30 * kRate); ++i)
    x[i] += float(gauss(engine));
  const Segmentation seg = SegmentSpeech(x, kRate, Flat());
  EXPECT_NEAR(seg.onset_s, s.onset_s, 0.015);
  EXPECT_NEAR(seg.offset_s, s.offset_s, 0.015);
  EXPECT_EQ(seg.groups, 2);
}

TEST(Segmentation, RefusesARecordingWithoutSpeech) {
  const Synthetic s{.onset_s = 10, .offset_s = 10, .click = false, .breath = false};
  EXPECT_THROW(SegmentSpeech(Make(s), kRate, Flat()), std::runtime_error);
  EXPECT_THROW(SegmentSpeech(std::vector<float>(100, 0.0f), kRate), std::runtime_error);
}

TEST(Segmentation, ChecksItsOptions) {
  SegmentOptions o;
  EXPECT_EQ(o.Check(), "");
  o.off_fraction = 0.6;  // above on_fraction
  EXPECT_NE(o.Check(), "");
}

}  // namespace
}  // namespace avp::stimuli
