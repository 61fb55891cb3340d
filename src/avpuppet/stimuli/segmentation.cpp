#include "avpuppet/stimuli/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "avpuppet/core/statistics.h"

namespace avp::stimuli {

std::string SegmentOptions::Check() const {
  if (!(frame_s > 0) || !(hop_s > 0) || hop_s > frame_s)
    return "segmentation: the frame must be positive and the hop no longer than it";
  if (!(floor_percentile >= 0 && floor_percentile < peak_percentile && peak_percentile <= 100))
    return "segmentation: need 0 <= floor percentile < peak percentile <= 100";
  if (!(pre_emphasis >= 0 && pre_emphasis < 1))
    return "segmentation: pre-emphasis must be in [0, 1)";
  if (!(off_fraction > 0 && off_fraction <= on_fraction && on_fraction < 1))
    return "segmentation: need 0 < off fraction <= on fraction < 1";
  if (min_speech_s < 0 || max_pause_s < 0) return "segmentation: negative minimum duration";
  return {};
}

Segmentation SegmentSpeech(std::span<const float> samples, int sample_rate,
                           const SegmentOptions& o) {
  if (std::string error = o.Check(); !error.empty()) throw std::invalid_argument(error);
  const auto frame = static_cast<std::size_t>(std::lround(o.frame_s * sample_rate));
  const auto hop = static_cast<std::size_t>(std::max(1L, std::lround(o.hop_s * sample_rate)));
  if (sample_rate <= 0 || frame == 0 || samples.size() < frame + 4 * hop)
    throw std::runtime_error("the recording is too short to segment");

  // DC removal and pre-emphasis, then frame energies in dB (a floor far below 16-bit
  // quantisation keeps digital silence finite).
  double mean = 0.0;
  for (float s : samples) mean += s;
  mean /= double(samples.size());
  std::vector<double> x(samples.size());
  for (std::size_t k = 0; k < x.size(); ++k)
    x[k] = (samples[k] - mean) - (k > 0 ? o.pre_emphasis * (samples[k - 1] - mean) : 0.0);
  const std::size_t count = (samples.size() - frame) / hop + 1;
  std::vector<double> level(count);
  for (std::size_t i = 0; i < count; ++i) {
    double energy = 0.0;
    for (std::size_t k = i * hop; k < i * hop + frame; ++k) energy += x[k] * x[k];
    level[i] = 10.0 * std::log10(energy / double(frame) + 1e-12);
  }

  Segmentation seg;
  seg.floor_db = Percentile(level, o.floor_percentile);
  seg.peak_db = Percentile(level, o.peak_percentile);
  const double range = seg.peak_db - seg.floor_db;
  if (range < o.min_dynamic_range_db) {
    char message[160];
    std::snprintf(message, sizeof message,
                  "no speech stands out of the noise (floor %.1f dB, peak %.1f dB re full scale)",
                  seg.floor_db, seg.peak_db);
    throw std::runtime_error(message);
  }
  seg.on_threshold_db = seg.floor_db + std::max(o.min_on_above_floor_db, o.on_fraction * range);
  seg.off_threshold_db = seg.floor_db + std::max(o.min_off_above_floor_db, o.off_fraction * range);
  seg.off_threshold_db = std::min(seg.off_threshold_db, seg.on_threshold_db);

  // Regions [first, last] of frames above the quiet threshold that contain loud frames.
  struct Region {
    std::size_t first, last, loud;
    double energy;  // of the loud frames, linear
    int parts;
  };
  std::vector<Region> regions;
  for (std::size_t i = 0; i < count;) {
    if (level[i] < seg.off_threshold_db) {
      ++i;
      continue;
    }
    Region r{i, i, 0, 0.0, 1};
    while (i < count && level[i] >= seg.off_threshold_db) {
      if (level[i] >= seg.on_threshold_db) ++r.loud, r.energy += std::pow(10.0, level[i] / 10);
      r.last = i++;
    }
    if (r.loud > 0) regions.push_back(r);
  }
  // Drop what is too brief to be speech, merge across short pauses, and keep the strongest
  // group: the utterance (a cough or a door well apart from it is not part of it).
  const double step = double(hop) / sample_rate;
  std::erase_if(regions, [&](const Region& r) { return double(r.loud) * step < o.min_speech_s; });
  std::vector<Region> merged;
  for (const Region& r : regions) {
    if (!merged.empty() && double(r.first - merged.back().last) * step < o.max_pause_s) {
      merged.back().last = r.last;
      merged.back().loud += r.loud;
      merged.back().energy += r.energy;
      merged.back().parts += r.parts;
    } else {
      merged.push_back(r);
    }
  }
  if (merged.empty())
    throw std::runtime_error("no sound loud and long enough to be speech (only clicks)");
  const Region& utterance =
      *std::max_element(merged.begin(), merged.end(),
                        [](const Region& a, const Region& b) { return a.energy < b.energy; });
  seg.regions = utterance.parts;
  seg.groups = static_cast<int>(merged.size());
  // A frame's time is its centre; the region spans from the first frame's centre to the last's.
  const double half = 0.5 * double(frame) / sample_rate;
  seg.onset_s = double(utterance.first) * step + half;
  seg.offset_s = double(utterance.last) * step + half;
  return seg;
}

}  // namespace avp::stimuli
