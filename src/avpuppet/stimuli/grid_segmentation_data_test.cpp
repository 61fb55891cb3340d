// Speech onset and offset from the audio alone against GRID's forced word alignments (talker
// s1, all 60 clips): the first word's start and the last word's end, 'sil' and 'sp' excluded.
// The alignments come at 10 ms resolution from an HMM aligner and are not acoustic boundaries:
// a word that starts with a stop (bin, place, blue...) starts there at the stop's closure,
// which is silent, so the energy onset comes at the burst, typically 40-50 ms later; and before
// some clips the aligner counts the recording's periodic background bumps as the start of
// 'lay' (up to half a second early). So the test states two tolerances: the median error is at
// most 50 ms, and most clips (3/4 of the onsets, 9/10 of the offsets) are within 100 ms. It
// prints the figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/io/grid_align.h"
#include "avpuppet/stimuli/stimuli_job.h"

namespace avp::stimuli {
namespace {

namespace fs = std::filesystem;

constexpr double kMedianToleranceS = 0.050;
constexpr double kClipToleranceS = 0.100;

TEST(GridSegmentation, OnsetsAndOffsetsMatchTheWordAlignments) {
  const auto data = FindDataDir();
  if (!data || !fs::is_directory(*data / "grid/s1"))
    GTEST_SKIP() << "no ../shared/data/grid/s1 (set AVP_DATA_DIR)";
  std::vector<fs::path> aligns;
  for (const auto& e : fs::directory_iterator(*data / "grid/s1"))
    if (e.path().extension() == ".align") aligns.push_back(e.path());
  std::sort(aligns.begin(), aligns.end());
  ASSERT_EQ(aligns.size(), 60u);

  std::vector<double> onset_errors, offset_errors;  // signed, seconds (measured - aligned)
  for (const fs::path& align : aligns) {
    std::vector<io::AlignedWord> words = io::ReadGridAlign(align);
    std::erase_if(words,
                  [](const io::AlignedWord& w) { return w.word == "sil" || w.word == "sp"; });
    ASSERT_FALSE(words.empty()) << align;
    fs::path video = align;
    video.replace_extension(".mpg");
    const RecordingAudio audio = AnalyseRecordingAudio(video);
    const double onset_error = audio.segmentation.onset_s - words.front().start_s;
    const double offset_error = audio.segmentation.offset_s - words.back().end_s;
    onset_errors.push_back(onset_error);
    offset_errors.push_back(offset_error);
    if (std::fabs(onset_error) > kClipToleranceS || std::fabs(offset_error) > kClipToleranceS)
      std::printf("%s: onset %.3f s (aligned %.3f, '%s'), offset %.3f s (aligned %.3f, '%s')\n",
                  video.filename().c_str(), audio.segmentation.onset_s, words.front().start_s,
                  words.front().word.c_str(), audio.segmentation.offset_s, words.back().end_s,
                  words.back().word.c_str());
  }
  const auto report = [](const char* name, const std::vector<double>& errors, double share) {
    std::vector<double> absolute;
    for (double e : errors) absolute.push_back(std::fabs(e));
    const auto within = [&](double t) {
      return std::count_if(absolute.begin(), absolute.end(), [&](double a) { return a <= t; });
    };
    std::sort(absolute.begin(), absolute.end());
    std::printf(
        "%s error over %zu clips: median |e| %.1f ms, 90th percentile %.1f ms, max %.1f ms, "
        "median signed %+.1f ms; within 50 ms: %td, within 100 ms: %td\n",
        name, errors.size(), 1000 * Median(absolute), 1000 * absolute[absolute.size() * 9 / 10],
        1000 * absolute.back(), 1000 * Median(errors), within(0.050), within(kClipToleranceS));
    EXPECT_LE(Median(absolute), kMedianToleranceS) << name;
    EXPECT_GE(double(within(kClipToleranceS)), share * double(errors.size())) << name;
  };
  report("onset", onset_errors, 0.75);
  report("offset", offset_errors, 0.90);
}

}  // namespace
}  // namespace avp::stimuli
