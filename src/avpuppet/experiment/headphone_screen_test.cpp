// The headphone screening's plan and sounds, measured in the WAV bytes a browser receives:
// the target 6 dB below the other two tones, the antiphase tone's channels opposite, the rest
// in phase; every arrangement drawn; the calibration noise at the tones' level.
#include "avpuppet/experiment/headphone_screen.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <utility>

namespace avp::experiment {
namespace {

struct Stereo {
  int channels = 0, sample_rate = 0, bits = 0;
  std::vector<double> left, right;  // in [-1, 1]
};

std::uint32_t Le(const std::string& s, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

Stereo ParseWav(const std::string& wav) {
  EXPECT_EQ(wav.substr(0, 4), "RIFF");
  EXPECT_EQ(wav.substr(8, 8), "WAVEfmt ");
  EXPECT_EQ(Le(wav, 4, 4), wav.size() - 8);
  EXPECT_EQ(Le(wav, 20, 2), 1u);  // PCM
  Stereo s{int(Le(wav, 22, 2)), int(Le(wav, 24, 4)), int(Le(wav, 34, 2)), {}, {}};
  EXPECT_EQ(wav.substr(36, 4), "data");
  EXPECT_EQ(Le(wav, 40, 4), wav.size() - 44);
  for (std::size_t at = 44; at + 4 <= wav.size(); at += 4) {
    s.left.push_back(std::int16_t(Le(wav, at, 2)) / 32767.0);
    s.right.push_back(std::int16_t(Le(wav, at + 2, 2)) / 32767.0);
  }
  return s;
}

double RmsDb(const std::vector<double>& x, std::size_t from, std::size_t to) {
  double sum = 0;
  for (std::size_t i = from; i < to; ++i) sum += x[i] * x[i];
  return 10 * std::log10(sum / double(to - from));
}

// Mean of left * right over the range, over the mean of left^2: +1 in phase, -1 in antiphase.
double Correlation(const Stereo& s, std::size_t from, std::size_t to) {
  double lr = 0, ll = 0;
  for (std::size_t i = from; i < to; ++i) {
    lr += s.left[i] * s.right[i];
    ll += s.left[i] * s.left[i];
  }
  return lr / ll;
}

TEST(HeadphoneScreen, PlanDrawsEveryArrangementFromTheSeed) {
  std::set<std::pair<int, int>> arrangements;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const std::vector<HeadphoneTrialPlan> plan = PlanHeadphoneScreen(seed);
    ASSERT_EQ(plan.size(), 6u);
    EXPECT_EQ(plan, PlanHeadphoneScreen(seed));  // reproducible
    for (const HeadphoneTrialPlan& t : plan) {
      EXPECT_GE(t.quiet, 1);
      EXPECT_LE(t.quiet, 3);
      EXPECT_GE(t.antiphase, 1);
      EXPECT_LE(t.antiphase, 3);
      EXPECT_NE(t.quiet, t.antiphase);
      arrangements.insert({t.quiet, t.antiphase});
    }
  }
  EXPECT_EQ(arrangements.size(), 6u);
  EXPECT_NE(PlanHeadphoneScreen(1), PlanHeadphoneScreen(2));
}

TEST(HeadphoneScreen, TrialSoundHasTheTargetSixDbDownAndOneToneInAntiphase) {
  const HeadphoneScreenOptions o;
  for (const HeadphoneTrialPlan plan :
       {HeadphoneTrialPlan{1, 2}, HeadphoneTrialPlan{3, 1}, HeadphoneTrialPlan{2, 3}}) {
    const Stereo s = ParseWav(HeadphoneTrialWav(plan));
    EXPECT_EQ(s.channels, 2);
    EXPECT_EQ(s.sample_rate, 44100);
    EXPECT_EQ(s.bits, 16);
    const std::size_t tone = 44100, gap = 22050;
    ASSERT_EQ(s.left.size(), 3 * tone + 2 * gap);
    for (int position = 1; position <= 3; ++position) {
      const std::size_t from = (position - 1) * (tone + gap), to = from + tone;
      // Ramps excluded: the steady part's level.
      const std::size_t ramp = 4410;
      const double level = RmsDb(s.left, from + ramp, to - ramp);
      EXPECT_NEAR(level, position == plan.quiet ? o.level_dbfs + o.target_db : o.level_dbfs, 0.05)
          << "tone " << position;
      EXPECT_NEAR(RmsDb(s.right, from + ramp, to - ramp), level, 0.01);
      EXPECT_NEAR(Correlation(s, from, to), position == plan.antiphase ? -1.0 : 1.0, 1e-6)
          << "tone " << position;
      EXPECT_LT(std::abs(s.left[from]), 1e-3) << "ramps in from silence";
      EXPECT_LT(std::abs(s.left[to - 1]), 2e-3) << "and back out";
      if (position < 3) {
        for (std::size_t i = to; i < to + gap; ++i) ASSERT_EQ(s.left[i], 0.0);
      }
    }
  }
}

TEST(HeadphoneScreen, CalibrationNoiseIsAtTheTonesLevelInBothEars) {
  const Stereo s = ParseWav(CalibrationNoiseWav(2.0));
  ASSERT_EQ(s.left.size(), 88200u);
  EXPECT_NEAR(RmsDb(s.left, 0, s.left.size()), HeadphoneScreenOptions().level_dbfs, 0.2);
  EXPECT_EQ(s.left, s.right);
  EXPECT_EQ(CalibrationNoiseWav(2.0), CalibrationNoiseWav(2.0));
}

}  // namespace
}  // namespace avp::experiment
