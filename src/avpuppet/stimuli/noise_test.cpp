#include "avpuppet/stimuli/noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace avp::stimuli {
namespace {

TEST(Noise, GaussianWithUnitVarianceAndReproducible) {
  const std::vector<float> a = GaussianNoise(200001, 42);
  double mean = 0.0, power = 0.0, fourth = 0.0;
  for (float x : a) mean += x, power += double(x) * x, fourth += std::pow(double(x), 4);
  mean /= double(a.size());
  power /= double(a.size());
  fourth /= double(a.size());
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(power, 1.0, 0.01);
  EXPECT_NEAR(fourth, 3.0, 0.1);  // Gaussian kurtosis
  EXPECT_EQ(GaussianNoise(200001, 42), a);
  EXPECT_NE(GaussianNoise(200001, 43), a);
  // White: neighbouring samples are uncorrelated.
  double lag1 = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i) lag1 += double(a[i]) * a[i - 1];
  EXPECT_NEAR(lag1 / double(a.size()), 0.0, 0.01);
}

TEST(Noise, OneStreamPerItemAndCondition) {
  const std::uint64_t base = NoiseSeed(1, "aba_1", "-6");
  EXPECT_EQ(NoiseSeed(1, "aba_1", "-6"), base);
  EXPECT_NE(NoiseSeed(2, "aba_1", "-6"), base);
  EXPECT_NE(NoiseSeed(1, "aba_2", "-6"), base);
  EXPECT_NE(NoiseSeed(1, "aba_1", "-12"), base);
  // The separator keeps ("ab", "a-6") and ("aba", "-6") apart.
  EXPECT_NE(NoiseSeed(1, "ab", "a-6"), base);
}

TEST(Noise, SnrOnTheSpeechPartOnly) {
  // A tone from sample 4000 to 12000 inside 16000 silent samples.
  std::vector<float> speech(16000, 0.0f);
  for (std::size_t i = 4000; i < 12000; ++i)
    speech[i] = float(0.3 * std::sin(2 * std::numbers::pi * 220.0 * double(i) / 16000.0));
  for (double snr : {20.0, 0.0, -6.0, -12.0, -18.0}) {
    const std::vector<float> noise = NoiseAtSnr(speech, 4000, 12000, snr, 9);
    EXPECT_NEAR(SnrDb(speech, noise, 4000, 12000), snr, 1e-4);
    // Over the whole clip, silences included, the SNR is lower by 10 log10(2) (half the clip is
    // speech), since the noise runs on through the margins at the same level.
    EXPECT_NEAR(SnrDb(speech, noise, 0, 16000), snr - 10 * std::log10(2.0), 0.15);
  }
  EXPECT_THROW(NoiseAtSnr(std::vector<float>(100, 0.0f), 0, 100, -6, 1), std::invalid_argument);
}

TEST(Noise, BandLimitedNoiseKeepsTheSnr) {
  std::vector<float> speech(20000, 0.0f);
  for (std::size_t i = 5000; i < 15000; ++i)
    speech[i] = float(0.3 * std::sin(2 * std::numbers::pi * 0.01 * double(i)));
  const std::vector<float> noise = NoiseAtSnr(speech, 5000, 15000, -12.0, 3, 0.2);
  EXPECT_NEAR(SnrDb(speech, noise, 5000, 15000), -12.0, 1e-4);
  // Above the band there is (almost) nothing: a second low-pass at the band edge changes
  // little, one at half the band removes about half the power.
  const double power = MeanPower(noise, 0, noise.size());
  EXPECT_NEAR(MeanPower(LowPass(noise, 0.22), 0, noise.size()) / power, 1.0, 0.03);
  EXPECT_NEAR(MeanPower(LowPass(noise, 0.1), 0, noise.size()) / power, 0.5, 0.03);
}

TEST(Noise, ClipSafeGain) {
  const std::vector<std::vector<float>> quiet = {{0.1f, -0.5f}, {0.2f}};
  EXPECT_EQ(ClipSafeGain(quiet, 0.9), 1.0);
  const std::vector<std::vector<float>> loud = {{0.1f, -1.8f}, {1.2f}};
  EXPECT_NEAR(ClipSafeGain(loud, 0.9), 0.5, 1e-7);
}

}  // namespace
}  // namespace avp::stimuli
