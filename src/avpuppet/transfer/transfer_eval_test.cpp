#include "avpuppet/transfer/transfer_eval.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avpuppet/transfer/word_reading.h"

namespace avp::transfer {
namespace {

constexpr double kFps = 25.0;

std::vector<io::AlignedWord> Words(std::initializer_list<std::pair<const char*, double>> spans) {
  std::vector<io::AlignedWord> out;
  double t = 0;
  for (const auto& [word, length] : spans) {
    out.push_back({t, t + length, word});
    t += length;
  }
  return out;
}

// A face whose opening is `open` everywhere except where `shut` says.
std::vector<FaceMeasures> Face(int frames, double open,
                               const std::vector<std::pair<int, int>>& shut) {
  std::vector<FaceMeasures> f(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    f[std::size_t(i)].face = true;
    f[std::size_t(i)].opening = open + 2 * std::sin(i * 0.7);
    f[std::size_t(i)].width = 40 + std::cos(i * 0.3);
    f[std::size_t(i)].jaw = 120 + f[std::size_t(i)].opening / 2;
    for (const auto& [a, b] : shut)
      if (i >= a && i < b) f[std::size_t(i)].opening = 0.5;
  }
  return f;
}

TEST(CompareFaces, FindsTheLagAndCountsClosuresFalseClosuresAndTheSilenceLevel) {
  // sil 0-10, bin 10-20, at 20-30, blue 30-40, sil 40-50 (frames at 25 fps).
  const auto words = Words({{"sil", 0.4}, {"bin", 0.4}, {"at", 0.4}, {"blue", 0.4}, {"sil", 0.4}});
  // The speaker's lips are shut in the leading silence, in "bin" and in "blue"; the avatar's
  // one frame later in "bin", not in "blue", and also in the middle of "at".
  const std::vector<FaceMeasures> speaker = Face(50, 20, {{0, 10}, {12, 15}, {32, 35}});
  std::vector<FaceMeasures> avatar = Face(50, 10, {{13, 16}, {24, 27}});
  for (int i = 0; i < 10; ++i) avatar[std::size_t(i)].opening = 6;  // half apart in silence
  TransferOptions options;
  const ClipTransfer c = CompareFaces("clip", speaker, avatar, words, kFps, options);
  EXPECT_EQ(c.faces_both, 50);
  EXPECT_EQ(c.closures.bilabial_words, 2);
  EXPECT_EQ(c.closures.speaker_closed, 2);
  EXPECT_EQ(c.closures.both_closed, 1);
  EXPECT_EQ(c.closures.other_words, 1);
  EXPECT_EQ(c.closures.false_closed, 1);
  ASSERT_EQ(c.closure_frames.size(), 2u);
  // The most closed frame of the word's window, which starts a frame early (the silent closure
  // of a word-initial stop): here the last frame of the shut silence.
  EXPECT_EQ(c.closure_frames[0], 9);
  EXPECT_GE(c.closure_frames[1], 32);
  EXPECT_LT(c.closure_frames[1], 35);
  EXPECT_NEAR(c.silence_speaker, 0.0, 1e-9);  // its 2nd percentile: shut
  EXPECT_NEAR(c.silence_avatar, (6 - c.avatar_p2) / (c.avatar_p95 - c.avatar_p2), 1e-9);
  // The width and jaw move identically (up to the lag-free offsets): r = 1.
  EXPECT_NEAR(c.width.r, 1.0, 1e-9);

  // A copy of the speaker one frame late: r below 1 at lag 0, 1 at lag +1.
  std::vector<FaceMeasures> late(speaker.size());
  for (std::size_t i = 1; i < speaker.size(); ++i) late[i] = speaker[i - 1];
  const ClipTransfer l = CompareFaces("late", speaker, late, {}, kFps, options);
  EXPECT_LT(l.opening.r, 0.95);
  EXPECT_NEAR(l.opening.best_r, 1.0, 1e-9);
  EXPECT_EQ(l.opening.best_lag, 1);
  EXPECT_TRUE(std::isnan(l.silence_speaker));
  EXPECT_EQ(l.closures.bilabial_words, 0);
  EXPECT_EQ(l.faces_both, 49);  // the late copy's first frame has no face
}

TEST(CompareFaces, PoolsClipsAndFormatsEveryClip) {
  TransferOptions options;
  const auto words = Words({{"sil", 0.4}, {"bin", 0.4}, {"at", 0.4}, {"sil", 0.4}});
  TransferReport report;
  report.avatar = "test";
  for (int k = 0; k < 3; ++k)
    report.clips.push_back(CompareFaces("clip" + std::to_string(k), Face(40, 20, {{11, 14}}),
                                        Face(40, 15, {{11, 14}}), words, kFps, options));
  PoolClips(report, options);
  EXPECT_EQ(report.closures.speaker_closed, 3);
  EXPECT_EQ(report.closures.both_closed, 3);
  EXPECT_GT(report.opening.r, 0.9);
  const std::string text = FormatTransferReport(report);
  for (const char* want : {"clip0", "clip1", "clip2", "pooled over 3 clips (test)", "3 of those"})
    EXPECT_NE(text.find(want), std::string::npos) << want << " in\n" << text;
  const std::string csv = ClipCsv(report.clips[0]);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 41);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "frame,time_s,speaker_face,avatar_face,speaker_opening,avatar_opening,speaker_width,"
            "avatar_width,speaker_jaw,avatar_jaw,speaker_eyelid,avatar_eyelid,speaker_corners,"
            "avatar_corners,speaker_brows,avatar_brows,word");
  EXPECT_NE(csv.find(",bin\n"), std::string::npos);
}

TEST(TransferOptions, RefusesBadValues) {
  TransferOptions o;
  EXPECT_EQ(o.Check(), "");
  o.closed_fraction = 1.5;
  EXPECT_NE(o.Check(), "");
  o = {};
  o.max_lag = -1;
  EXPECT_NE(o.Check(), "");
  EXPECT_THROW(EvaluateTransfer({}, {}), std::invalid_argument);
}

// GRID-like sentences from three words per slot, each word a mouth movement of its own (an
// opening pattern of its own over the word's frames).
ClipTransfer Sentence(int index, std::mt19937& rng, double scale, double offset, double noise) {
  std::vector<io::AlignedWord> words = {{0.0, 0.4, "sil"}};
  std::vector<FaceMeasures> face(static_cast<std::size_t>(10 + 6 * 12 + 10));
  std::normal_distribution<double> jitter(0.0, 0.3);
  std::normal_distribution<double> wild(0.0, 1.0);
  for (int slot = 0; slot < 6; ++slot) {
    const int choice = (index * (slot + 1) + slot) % 3;
    const int first = 10 + slot * 12;
    words.push_back({first / kFps, (first + 12) / kFps,
                     std::string(kGridSlots[std::size_t(slot)]) + std::to_string(choice)});
    for (int i = 0; i < 12; ++i) {
      const double shape = std::sin((choice + 1) * 3.14159 * i / 11.0);
      FaceMeasures& f = face[std::size_t(first + i)];
      f.opening = 10 + 8 * shape + jitter(rng);
      f.width = 40 - 3 * shape + jitter(rng);
      f.jaw = 120 + 4 * shape + jitter(rng);
    }
  }
  words.push_back({(10 + 72) / kFps, (10 + 72 + 10) / kFps, "sil"});
  for (FaceMeasures& f : face) {
    f.face = true;
    if (f.opening == 0) f.opening = 2, f.width = 40, f.jaw = 118;
  }
  std::vector<FaceMeasures> avatar = face;
  for (FaceMeasures& f : avatar) {
    f.opening = offset + scale * f.opening + noise * 8 * wild(rng);
    f.width = offset + scale * f.width + noise * 3 * wild(rng);
    f.jaw = offset + scale * f.jaw + noise * 4 * wild(rng);
  }
  return CompareFaces("s" + std::to_string(index), face, avatar, words, kFps, {});
}

TEST(ReadWords, AnAvatarThatMovesLikeTheSpeakerAtItsOwnScaleReadsAsWellAndNoiseReadsWorse) {
  std::mt19937 rng(7);
  std::vector<ClipTransfer> faithful, noisy;
  for (int i = 0; i < 24; ++i) faithful.push_back(Sentence(i, rng, 0.5, 3.0, 0.0));
  for (int i = 0; i < 24; ++i) noisy.push_back(Sentence(i, rng, 0.5, 3.0, 3.0));
  const WordReading good = ReadWords(faithful);
  EXPECT_EQ(good.clips, 24);
  EXPECT_EQ(good.words, 6 * 24);
  EXPECT_EQ(good.slots[0].classes, 3);
  EXPECT_GT(good.SpeakerAccuracy(), 0.9);
  EXPECT_NEAR(good.Ratio(), 1.0, 0.05);
  const WordReading bad = ReadWords(noisy);
  EXPECT_GT(bad.SpeakerAccuracy(), 0.9);
  EXPECT_LT(bad.Ratio(), 0.8);
  EXPECT_NE(FormatWordReading(good).find("the avatar reads at"), std::string::npos);
  // Too few clips: nothing read.
  EXPECT_EQ(ReadWords({faithful[0], faithful[1]}).words, 0);
}

}  // namespace
}  // namespace avp::transfer
