#include "avpuppet/eval/closure_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <stdexcept>

#include "avpuppet/core/statistics.h"

namespace avp::eval {
namespace {

using articulatory::ArticulatoryModel;

struct FrameOpening {
  double timestamp_s;
  double model;
  double raw;
};

double FramePeriod(const std::vector<FrameOpening>& frames) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < frames.size(); ++i)
    steps.push_back(frames[i].timestamp_s - frames[i - 1].timestamp_s);
  if (steps.empty()) return 0.04;
  const double step = Median(std::move(steps));
  return step > 0 ? step : 0.04;
}

// The smallest opening in [from, to) seconds (frame timestamps), or nothing.
std::optional<double> MinOpening(const std::vector<FrameOpening>& frames, double from, double to,
                                 double FrameOpening::*which) {
  std::optional<double> best;
  for (const FrameOpening& f : frames)
    if (f.timestamp_s >= from - 1e-6 && f.timestamp_s < to - 1e-6)
      best = best ? std::min(*best, f.*which) : f.*which;
  return best;
}

double Auc(const std::vector<double>& positives, const std::vector<double>& negatives) {
  if (positives.empty() || negatives.empty()) return 0.0;
  double wins = 0.0;
  for (double p : positives)
    for (double n : negatives) wins += p < n ? 1.0 : (p == n ? 0.5 : 0.0);
  return wins / (static_cast<double>(positives.size()) * static_cast<double>(negatives.size()));
}

}  // namespace

LabialClass ClassifyGridWord(std::string_view word) {
  static const std::set<std::string_view> kBilabial = {"bin",    "blue", "by", "place",
                                                       "please", "b",    "p",  "m"};
  static const std::set<std::string_view> kLabiodental = {"f", "v", "four", "five", "seven"};
  if (word == "sil" || word == "sp") return LabialClass::kSilence;
  if (kBilabial.contains(word)) return LabialClass::kBilabial;
  if (kLabiodental.contains(word)) return LabialClass::kLabiodental;
  return LabialClass::kOther;
}

SearchWindow WordSearchWindow(const io::AlignedWord& w, LabialClass kind, double frame_s,
                              const ClosureOptions& options) {
  if (kind == LabialClass::kBilabial)
    return {w.start_s - options.bilabial_lead_frames * frame_s, w.end_s};
  return {w.start_s + options.other_margin_frames * frame_s,
          w.end_s - options.other_margin_frames * frame_s};
}

ClosureReport EvaluateClosures(const ArticulatoryModel& model,
                               const std::vector<AlignedClip>& clips,
                               const ClosureOptions& options) {
  ClosureReport report;
  std::vector<std::vector<FrameOpening>> openings;
  std::vector<double> all_model, all_raw;
  for (const AlignedClip& clip : clips) {
    std::vector<FrameOpening>& frames = openings.emplace_back();
    for (const TrackRecord& r : clip.track) {
      if (!r.success) continue;
      const articulatory::ArticulatoryFit fit = articulatory::FitShape(model, r.landmarks);
      const double raw =
          articulatory::InnerLipOpening(articulatory::ToHeadFrame(r.landmarks, fit.head_to_image));
      const double modelled = articulatory::InnerLipOpening(model.Reconstruct(fit.parameters));
      frames.push_back({r.timestamp_s, modelled, raw});
      all_model.push_back(modelled);
      all_raw.push_back(raw);
    }
    report.frames += static_cast<int>(frames.size());
  }
  report.clips = static_cast<int>(clips.size());
  if (all_model.empty()) throw std::invalid_argument("no clip has a tracked frame");

  const auto evaluate = [&](double FrameOpening::*which, const std::vector<double>& all,
                            ClosureScore& score, bool count_skipped) {
    score.closed_level = Percentile(all, 100 * options.closed_quantile);
    score.open_level = Percentile(all, 100 * options.open_quantile);
    score.threshold =
        score.closed_level + options.range_fraction * (score.open_level - score.closed_level);
    std::vector<double> bilabial_minima, other_minima;
    for (std::size_t c = 0; c < clips.size(); ++c) {
      const std::vector<FrameOpening>& frames = openings[c];
      const double dt = FramePeriod(frames);
      for (const io::AlignedWord& w : clips[c].words) {
        const LabialClass kind = ClassifyGridWord(w.word);
        if (kind == LabialClass::kSilence) continue;
        const SearchWindow window = WordSearchWindow(w, kind, dt, options);
        const std::optional<double> minimum = MinOpening(frames, window.from_s, window.to_s, which);
        if (!minimum) {
          if (count_skipped) ++report.words_skipped;
          continue;
        }
        const bool closed = *minimum < score.threshold;
        switch (kind) {
          case LabialClass::kBilabial:
            ++score.bilabial_words;
            score.bilabial_closed += closed;
            bilabial_minima.push_back(*minimum);
            break;
          case LabialClass::kLabiodental:
            ++score.labiodental_words;
            score.labiodental_closed += closed;
            break;
          case LabialClass::kOther: {
            ++score.other_words;
            score.other_closed += closed;
            other_minima.push_back(*minimum);
            auto& [n_closed, n_total] = score.other_by_word[w.word];
            n_closed += closed;
            ++n_total;
            break;
          }
          case LabialClass::kSilence:
            break;
        }
      }
    }
    score.auc = Auc(bilabial_minima, other_minima);
  };
  evaluate(&FrameOpening::model, all_model, report.model, true);
  evaluate(&FrameOpening::raw, all_raw, report.raw, false);
  return report;
}

std::string FormatClosureReport(const ClosureReport& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%d clips, %d frames with a face, %d words without frames\n",
                r.clips, r.frames, r.words_skipped);
  out += line;
  out += "                      model parameters   raw inner-lip distance\n";
  const auto row = [&](const char* label, const std::string& a, const std::string& b) {
    std::snprintf(line, sizeof line, "  %-20s%-19s%s\n", label, a.c_str(), b.c_str());
    out += line;
  };
  const auto fraction = [](int k, int n) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%d/%d = %.1f %%", k, n, n ? 100.0 * k / n : 0.0);
    return std::string(buf);
  };
  const auto number = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    return std::string(buf);
  };
  row("bilabial closed", fraction(r.model.bilabial_closed, r.model.bilabial_words),
      fraction(r.raw.bilabial_closed, r.raw.bilabial_words));
  row("other closed", fraction(r.model.other_closed, r.model.other_words),
      fraction(r.raw.other_closed, r.raw.other_words));
  row("labiodental closed", fraction(r.model.labiodental_closed, r.model.labiodental_words),
      fraction(r.raw.labiodental_closed, r.raw.labiodental_words));
  row("AUC (no threshold)", number(r.model.auc), number(r.raw.auc));
  row("threshold", number(r.model.threshold), number(r.raw.threshold));
  row("closed .. open", number(r.model.closed_level) + " .. " + number(r.model.open_level),
      number(r.raw.closed_level) + " .. " + number(r.raw.open_level));
  std::vector<std::pair<double, std::string>> worst;
  for (const auto& [word, counts] : r.model.other_by_word)
    if (counts.first > 0) worst.push_back({-double(counts.first) / counts.second, word});
  std::sort(worst.begin(), worst.end());
  if (!worst.empty()) {
    out += "  false closures by word (model):";
    for (std::size_t i = 0; i < worst.size() && i < 8; ++i) {
      const auto& counts = r.model.other_by_word.at(worst[i].second);
      std::snprintf(line, sizeof line, " %s %d/%d", worst[i].second.c_str(), counts.first,
                    counts.second);
      out += line;
    }
    out += "\n";
  }
  return out;
}

}  // namespace avp::eval
