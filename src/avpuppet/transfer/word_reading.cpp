#include "avpuppet/transfer/word_reading.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "avpuppet/core/statistics.h"

namespace avp::transfer {
namespace {

constexpr std::array<double FaceMeasures::*, 3> kMeasures = {
    &FaceMeasures::opening, &FaceMeasures::width, &FaceMeasures::jaw};

// A face's level and spread per measure, over all its frames in all clips.
struct Normaliser {
  std::array<double, kMeasures.size()> median{}, spread{};
};

Normaliser NormaliserOf(const std::vector<ClipTransfer>& clips,
                        std::vector<FaceMeasures> ClipTransfer::*face) {
  Normaliser n;
  for (std::size_t m = 0; m < kMeasures.size(); ++m) {
    std::vector<double> v;
    for (const ClipTransfer& c : clips)
      for (const FaceMeasures& f : c.*face)
        if (f.face) v.push_back(f.*kMeasures[m]);
    n.median[m] = Median(v);
    n.spread[m] = std::max(Percentile(v, 95) - Percentile(v, 5), 1e-6);
  }
  return n;
}

// The words of a GRID sentence, silences left out; empty unless there are six.
std::vector<io::AlignedWord> SpokenWords(const std::vector<io::AlignedWord>& words) {
  std::vector<io::AlignedWord> out;
  for (const io::AlignedWord& w : words)
    if (w.word != "sil" && w.word != "sp") out.push_back(w);
  if (out.size() != kGridSlots.size()) out.clear();
  return out;
}

// The word's movement: each normalised measure at `samples` times over its frames (one frame
// either side), interpolated between the frames with a face; nullopt if the word has none.
std::optional<std::vector<double>> WordFeatures(const std::vector<FaceMeasures>& track,
                                                const io::AlignedWord& w, double fps,
                                                const Normaliser& norm, int samples) {
  const long n = long(track.size());
  const long first = std::clamp(std::lround(w.start_s * fps) - 1, 0L, n);
  const long last = std::clamp(std::lround(w.end_s * fps) + 1, first, n);
  std::vector<long> faces;
  for (long i = first; i < last; ++i)
    if (track[std::size_t(i)].face) faces.push_back(i);
  if (faces.empty()) return std::nullopt;
  std::vector<double> out;
  for (std::size_t m = 0; m < kMeasures.size(); ++m) {
    const auto value = [&](long i) {
      return (track[std::size_t(i)].*kMeasures[m] - norm.median[m]) / norm.spread[m];
    };
    for (int j = 0; j < samples; ++j) {
      const double t =
          double(first) + (samples > 1 ? double(j) * double(last - 1 - first) / (samples - 1) : 0);
      // The face frames either side of t.
      const auto above = std::lower_bound(faces.begin(), faces.end(), long(std::ceil(t)));
      if (above == faces.end()) {
        out.push_back(value(faces.back()));
      } else if (above == faces.begin() || double(*above) == t) {
        out.push_back(value(*above));
      } else {
        const long hi = *above, lo = *(above - 1);
        const double f = (t - double(lo)) / double(hi - lo);
        out.push_back((1 - f) * value(lo) + f * value(hi));
      }
    }
  }
  return out;
}

struct Sample {
  std::string word;
  std::vector<double> speaker, avatar;
};

double Distance2(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]) * (a[i] - b[i]);
  return d;
}

// k-nearest-neighbour vote among `train` (the speaker's samples); ties go to the word with the
// nearest member.
std::string Classify(const std::vector<const Sample*>& train, const std::vector<double>& x, int k) {
  std::vector<std::pair<double, const std::string*>> near;
  for (const Sample* s : train) near.push_back({Distance2(s->speaker, x), &s->word});
  const std::size_t kk = std::min<std::size_t>(std::size_t(std::max(k, 1)), near.size());
  std::partial_sort(near.begin(), near.begin() + long(kk), near.end());
  std::map<std::string, std::pair<int, double>> votes;  // word -> (votes, -nearest distance)
  for (std::size_t i = 0; i < kk; ++i) {
    auto& v = votes.try_emplace(*near[i].second, 0, -near[i].first).first->second;
    ++v.first;
  }
  return std::max_element(votes.begin(), votes.end(),
                          [](const auto& a, const auto& b) { return a.second < b.second; })
      ->first;
}

}  // namespace

WordReading ReadWords(const std::vector<ClipTransfer>& clips, const WordReadingOptions& options) {
  WordReading out;
  const Normaliser speaker = NormaliserOf(clips, &ClipTransfer::speaker);
  const Normaliser avatar = NormaliserOf(clips, &ClipTransfer::avatar);
  // samples[clip][slot]; clips without six words or a face in some word drop out.
  std::vector<std::array<Sample, kGridSlots.size()>> samples;
  for (const ClipTransfer& c : clips) {
    const std::vector<io::AlignedWord> words = SpokenWords(c.words);
    if (words.empty()) continue;
    std::array<Sample, kGridSlots.size()> clip;
    bool complete = true;
    for (std::size_t k = 0; k < words.size() && complete; ++k) {
      const auto s = WordFeatures(c.speaker, words[k], c.fps, speaker, options.samples);
      const auto a = WordFeatures(c.avatar, words[k], c.fps, avatar, options.samples);
      complete = s && a;
      if (complete) clip[k] = {words[k].word, *s, *a};
    }
    if (complete) samples.push_back(std::move(clip));
  }
  if (samples.size() < 3) return out;
  out.clips = int(samples.size());
  for (std::size_t slot = 0; slot < kGridSlots.size(); ++slot) {
    SlotScore& score = out.slots[slot];
    std::set<std::string> classes;
    for (const auto& clip : samples) classes.insert(clip[slot].word);
    score.classes = int(classes.size());
    for (std::size_t test = 0; test < samples.size(); ++test) {
      std::vector<const Sample*> train;
      for (std::size_t i = 0; i < samples.size(); ++i)
        if (i != test) train.push_back(&samples[i][slot]);
      const Sample& x = samples[test][slot];
      ++score.words;
      score.speaker_correct += Classify(train, x.speaker, options.neighbours) == x.word;
      score.avatar_correct += Classify(train, x.avatar, options.neighbours) == x.word;
    }
    out.words += score.words;
    out.speaker_correct += score.speaker_correct;
    out.avatar_correct += score.avatar_correct;
  }
  return out;
}

std::string FormatWordReading(const WordReading& r) {
  if (!r.words) return "word reading: needs at least 3 clips with six-word GRID alignments\n";
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line,
                "word reading (%d clips, leave one clip out, trained on the speaker's words):\n",
                r.clips);
  out += line;
  for (std::size_t k = 0; k < kGridSlots.size(); ++k) {
    const SlotScore& s = r.slots[k];
    std::snprintf(line, sizeof line, "  %-12s %2d words  chance %.2f  speaker %.2f  avatar %.2f\n",
                  kGridSlots[k], s.classes, s.classes ? 1.0 / s.classes : kNaN,
                  s.words ? double(s.speaker_correct) / s.words : kNaN,
                  s.words ? double(s.avatar_correct) / s.words : kNaN);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "  all slots: speaker %.3f (%d of %d), avatar %.3f (%d): the avatar reads at "
                "%.2f of the speaker\n",
                r.SpeakerAccuracy(), r.speaker_correct, r.words, r.AvatarAccuracy(),
                r.avatar_correct, r.Ratio());
  out += line;
  return out;
}

}  // namespace avp::transfer
