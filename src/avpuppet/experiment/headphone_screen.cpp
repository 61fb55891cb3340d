#include "avpuppet/experiment/headphone_screen.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "avpuppet/experiment/design.h"

namespace avp::experiment {
namespace {

// Interleaved left/right samples in [-1, 1] -> a 16-bit PCM stereo WAV file.
std::string StereoWav(const std::vector<float>& interleaved, int sample_rate) {
  const auto u16 = [](std::string& out, std::uint16_t v) {
    out += char(v & 0xff);
    out += char(v >> 8);
  };
  const auto u32 = [&](std::string& out, std::uint32_t v) {
    u16(out, std::uint16_t(v & 0xffff));
    u16(out, std::uint16_t(v >> 16));
  };
  const std::uint32_t data_bytes = std::uint32_t(interleaved.size() * 2);
  std::string out;
  out.reserve(44 + data_bytes);
  out += "RIFF";
  u32(out, 36 + data_bytes);
  out += "WAVEfmt ";
  u32(out, 16);
  u16(out, 1);  // PCM
  u16(out, 2);  // stereo
  u32(out, std::uint32_t(sample_rate));
  u32(out, std::uint32_t(sample_rate) * 4);  // bytes per second
  u16(out, 4);                               // bytes per frame
  u16(out, 16);
  out += "data";
  u32(out, data_bytes);
  for (const float x : interleaved) {
    const long v = std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f);
    u16(out, std::uint16_t(static_cast<std::int16_t>(v)));
  }
  return out;
}

double Amplitude(double rms_dbfs) {  // of a sine with that RMS
  return std::sqrt(2.0) * std::pow(10.0, rms_dbfs / 20.0);
}

}  // namespace

std::vector<HeadphoneTrialPlan> PlanHeadphoneScreen(std::uint64_t seed,
                                                    const HeadphoneScreenOptions& options) {
  Random random(seed ^ 0x6865616470686f6eULL);  // "headphon": apart from the session's draws
  std::vector<HeadphoneTrialPlan> plan;
  for (int i = 0; i < options.trials; ++i) {
    const int quiet = 1 + int(random.Below(3));
    const int other = 1 + int(random.Below(2));  // the 1st or 2nd of the two other positions
    const int antiphase = other < quiet ? other : other + 1;
    plan.push_back({quiet, antiphase});
  }
  return plan;
}

std::string HeadphoneTrialWav(const HeadphoneTrialPlan& plan,
                              const HeadphoneScreenOptions& options) {
  const int rate = options.sample_rate;
  const int tone = int(std::lround(options.tone_s * rate));
  const int ramp = int(std::lround(options.ramp_s * rate));
  const int gap = int(std::lround(options.gap_s * rate));
  std::vector<float> samples;
  samples.reserve(std::size_t(2 * (3 * tone + 2 * gap)));
  for (int position = 1; position <= 3; ++position) {
    if (position > 1) samples.insert(samples.end(), std::size_t(2 * gap), 0.0f);
    const double amplitude =
        Amplitude(options.level_dbfs + (position == plan.quiet ? options.target_db : 0.0));
    const double right_sign = position == plan.antiphase ? -1.0 : 1.0;
    for (int n = 0; n < tone; ++n) {
      const int edge = std::min(n, tone - 1 - n);
      const double envelope =
          edge >= ramp ? 1.0 : 0.5 - 0.5 * std::cos(std::numbers::pi * edge / ramp);
      const double x =
          amplitude * envelope * std::sin(2.0 * std::numbers::pi * options.tone_hz * n / rate);
      samples.push_back(float(x));
      samples.push_back(float(right_sign * x));
    }
  }
  return StereoWav(samples, rate);
}

std::string CalibrationNoiseWav(double seconds, const HeadphoneScreenOptions& options) {
  // Uniform white noise in [-a, a] has RMS a / sqrt(3).
  const double a = std::sqrt(3.0) * std::pow(10.0, options.level_dbfs / 20.0);
  Random random(0x63616c6962726174ULL);  // the same noise every time
  const int frames = int(std::lround(seconds * options.sample_rate));
  std::vector<float> samples;
  samples.reserve(std::size_t(2 * frames));
  for (int n = 0; n < frames; ++n) {
    const double u = double(random.Next() >> 11) / double(1ULL << 53);  // [0, 1)
    const float x = float(a * (2.0 * u - 1.0));
    samples.push_back(x);
    samples.push_back(x);
  }
  return StereoWav(samples, options.sample_rate);
}

}  // namespace avp::experiment
