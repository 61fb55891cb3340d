// White Gaussian noise at a given SNR, the SNR measured on the speech part only (paper section
// 4.1.2: "the SNR was computed on the word part only"). The noise covers the whole clip,
// margins included, at the level the speech part sets.
//
// Reproducible: the noise comes from std::mt19937_64 (whose output the C++ standard fixes)
// through our own Box-Muller transform (std::normal_distribution is not the same across
// standard libraries), so one seed gives the same samples on every platform.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace avp::stimuli {

// `count` samples of zero-mean, unit-variance Gaussian noise from `seed`.
std::vector<float> GaussianNoise(std::size_t count, std::uint64_t seed);

// The seed of one item's noise at one condition: a hash of the user's seed, the item id and the
// condition's name (e.g. "-6"), so every (item, SNR) has its own stream and adding items or
// SNRs changes no other stream.
std::uint64_t NoiseSeed(std::uint64_t seed, std::string_view item, std::string_view condition);

// Sum of squares over samples [first, last) divided by their count.
double MeanPower(std::span<const float> x, std::size_t first, std::size_t last);

// 10 log10(power(speech) / power(noise)) over samples [first, last).
double SnrDb(std::span<const float> speech, std::span<const float> noise, std::size_t first,
             std::size_t last);

// `x` low-passed at `cutoff` (a fraction of the sample rate, < 0.5) by a windowed-sinc FIR
// (Blackman, `taps` odd), zero phase (no delay).
std::vector<float> LowPass(std::span<const float> x, double cutoff, int taps = 255);

// Gaussian noise as long as `speech`, scaled so that SnrDb(speech, noise, first, last) is
// exactly `snr_db` for these samples (not only on average). With bandwidth < 0.5 (a fraction of
// the sample rate) the noise is white up to there only: an AAC encoder keeps no more than about
// 21 kHz of a 44.1 kHz signal, and noise it would drop must not count in the SNR. Throws
// std::invalid_argument for an empty or silent speech part.
std::vector<float> NoiseAtSnr(std::span<const float> speech, std::size_t first, std::size_t last,
                              double snr_db, std::uint64_t seed, double bandwidth = 0.5);

// The largest gain <= 1 that keeps every sample of every signal within +-limit.
double ClipSafeGain(std::span<const std::vector<float>> signals, double limit);

}  // namespace avp::stimuli
