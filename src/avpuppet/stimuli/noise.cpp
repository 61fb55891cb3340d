#include "avpuppet/stimuli/noise.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace avp::stimuli {

std::vector<float> GaussianNoise(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  // Uniform in (0, 1]: 53 random bits, never 0 (log(0) below).
  const auto uniform = [&] { return (double(engine() >> 11) + 1.0) * 0x1.0p-53; };
  std::vector<float> noise(count);
  for (std::size_t i = 0; i < count; i += 2) {
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double phi = 2.0 * std::numbers::pi * uniform();
    noise[i] = float(r * std::cos(phi));
    if (i + 1 < count) noise[i + 1] = float(r * std::sin(phi));
  }
  return noise;
}

std::uint64_t NoiseSeed(std::uint64_t seed, std::string_view item, std::string_view condition) {
  // FNV-1a over the parts (with a separator), finished by splitmix64's mixer.
  std::uint64_t h = 0xcbf29ce484222325ull;
  const auto add = [&](std::string_view text) {
    for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
    h = (h ^ 0xff) * 0x100000001b3ull;
  };
  for (int i = 0; i < 8; ++i) h = (h ^ ((seed >> (8 * i)) & 0xff)) * 0x100000001b3ull;
  add(item);
  add(condition);
  h += 0x9e3779b97f4a7c15ull;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
  return h ^ (h >> 31);
}

double MeanPower(std::span<const float> x, std::size_t first, std::size_t last) {
  if (first >= last || last > x.size()) throw std::invalid_argument("MeanPower: bad range");
  double sum = 0.0;
  for (std::size_t i = first; i < last; ++i) sum += double(x[i]) * double(x[i]);
  return sum / double(last - first);
}

double SnrDb(std::span<const float> speech, std::span<const float> noise, std::size_t first,
             std::size_t last) {
  return 10.0 * std::log10(MeanPower(speech, first, last) / MeanPower(noise, first, last));
}

std::vector<float> LowPass(std::span<const float> x, double cutoff, int taps) {
  if (!(cutoff > 0 && cutoff < 0.5) || taps < 3 || taps % 2 == 0)
    throw std::invalid_argument("LowPass: bad cutoff or tap count");
  const int half = taps / 2;
  std::vector<double> h(static_cast<std::size_t>(taps));
  double sum = 0.0;
  for (int k = -half; k <= half; ++k) {
    const double sinc =
        k == 0 ? 2 * cutoff : std::sin(2 * std::numbers::pi * cutoff * k) / (std::numbers::pi * k);
    const double w = 0.42 + 0.5 * std::cos(std::numbers::pi * k / half) +
                     0.08 * std::cos(2 * std::numbers::pi * k / half);
    h[std::size_t(k + half)] = sinc * w;
    sum += sinc * w;
  }
  for (double& v : h) v /= sum;
  std::vector<float> y(x.size());
  const auto n = std::ptrdiff_t(x.size());
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int k = -half; k <= half; ++k) {
      const std::ptrdiff_t j = i - k;
      if (j >= 0 && j < n) acc += h[std::size_t(k + half)] * x[std::size_t(j)];
    }
    y[std::size_t(i)] = float(acc);
  }
  return y;
}

std::vector<float> NoiseAtSnr(std::span<const float> speech, std::size_t first, std::size_t last,
                              double snr_db, std::uint64_t seed, double bandwidth) {
  const double speech_power = MeanPower(speech, first, last);
  if (!(speech_power > 0)) throw std::invalid_argument("the speech part is silent");
  std::vector<float> noise = GaussianNoise(speech.size(), seed);
  if (bandwidth < 0.5) noise = LowPass(noise, bandwidth);
  const double noise_power = MeanPower(noise, first, last);
  const double scale = std::sqrt(speech_power / noise_power * std::pow(10.0, -snr_db / 10.0));
  for (float& n : noise) n = float(n * scale);
  return noise;
}

double ClipSafeGain(std::span<const std::vector<float>> signals, double limit) {
  double peak = 0.0;
  for (const std::vector<float>& s : signals)
    for (float x : s) peak = std::max(peak, double(std::fabs(x)));
  return peak > limit ? limit / peak : 1.0;
}

}  // namespace avp::stimuli
