// The whole stimuli job on two GRID clips (talker s1): what a lab would check before running
// an experiment with the files. Made once for all tests (tracking and avatar rendering are the
// slow part).
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/pass_recorder.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/csv_reader.h"
#include "avpuppet/stimuli/noise.h"
#include "avpuppet/stimuli/stimuli_job.h"
#include "avpuppet/tracking/face_tracker.h"
#include "avpuppet/video/audio_io.h"
#include "avpuppet/video/ffprobe.h"
#include "avpuppet/video/opencv_interop.h"
#include "avpuppet/video/video_source.h"

namespace avp::stimuli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kModalities[] = {"HAV", "AAV", "HAO", "AAO"};

class GridStimuli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto data = FindDataDir();
    if (!data || !fs::is_directory(*data / "grid/s1")) return;
    dir_ = new avp::testing::TempDir;
    const fs::path list = *dir_ / "list.csv";
    std::ofstream(list) << "video,consonant,vowel,item,speaker\n"
                        << (*data / "grid/s1/bbaf2n.mpg").string() << ",b,i,bbaf2n,s1\n"
                        << (*data / "grid/s1/bbal6n.mpg").string() << ",b,i,bbal6n,s1\n";
    StimuliOptions options;
    options.keep_signals = true;
    options.avatar.width = 320;
    options.avatar.height = 256;
    log_ = new std::vector<std::string>;
    options.log = [](const std::string& message) { log_->push_back(message); };
    progress_ = new avp::testing::PassRecorder;
    options.progress = progress_->Hook();
    result_ = new StimuliResult(MakeStimuli(list, *dir_ / "out", options));
    std::printf("made %d files for %zu recordings in %.1f s\n", result_->files,
                result_->items.size(), result_->seconds);
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
    delete log_;
    delete progress_;
    result_ = nullptr;
    dir_ = nullptr;
    log_ = nullptr;
    progress_ = nullptr;
  }
  void SetUp() override {
    if (!result_) GTEST_SKIP() << "no ../shared/data/grid/s1 (set AVP_DATA_DIR)";
  }
  static fs::path Out(const std::string& file) { return *dir_ / "out" / file; }
  static video::AudioTrack Decode(const std::string& file) {
    std::optional<video::AudioTrack> track = video::DecodeAudio(Out(file));
    if (!track) throw std::runtime_error(file + ": no audio");
    return *track;
  }

  static avp::testing::TempDir* dir_;
  static StimuliResult* result_;
  static std::vector<std::string>* log_;         // the job's progress messages
  static avp::testing::PassRecorder* progress_;  // the job's progress hook's calls
};
avp::testing::TempDir* GridStimuli::dir_ = nullptr;
StimuliResult* GridStimuli::result_ = nullptr;
std::vector<std::string>* GridStimuli::log_ = nullptr;
avp::testing::PassRecorder* GridStimuli::progress_ = nullptr;

// Every pass over frames reports them (issue 20): tracking each recording, decoding its cut
// again, encoding the human videos and rendering the avatar's, each under its own name.
TEST_F(GridStimuli, EveryPassReportsItsFramesUpToTheTotal) {
  EXPECT_EQ(progress_->Problems(), "");
  std::vector<std::string> expected = {"tracking bbaf2n.mpg (1/2)", "tracking bbal6n.mpg (2/2)"};
  for (const std::string item : {"bbaf2n", "bbal6n"})
    for (const std::string& pass :
         {"decoding the cut of " + item, "encoding " + item + " HAV", "encoding " + item + " HAO",
          "rendering " + item + " AAV", "rendering " + item + " AAO"})
      expected.push_back(pass);
  EXPECT_EQ(progress_->Passes(), expected);
  for (const avp::testing::PassRecorder::Call& call : progress_->calls()) {
    if (call.pass.starts_with("tracking ")) {
      EXPECT_EQ(call.total, 75) << call.pass;
    }
  }
}

// Without a model, the speaker's model is calibrated on both recordings' tracks, and the same
// tracks are then fitted: each recording is tracked once (it was twice).
TEST_F(GridStimuli, EachRecordingIsTrackedOnce) {
  for (const char* item : {"bbaf2n", "bbal6n"}) {
    const std::string prefix = std::string(item) + ": tracking ";
    EXPECT_EQ(std::count_if(log_->begin(), log_->end(),
                            [&](const std::string& m) { return m.rfind(prefix, 0) == 0; }),
              1)
        << item;
  }
}

TEST_F(GridStimuli, ManifestListsEveryFile) {
  io::CsvReader csv(Out("manifest.csv"));
  std::string header;
  for (auto name : csv.header()) header += (header.empty() ? "" : ",") + std::string(name);
  EXPECT_EQ(header,
            "file,item,consonant,vowel,modality,snr_db,speaker,width,height,framing,"
            "audio_offset_ms");
  int rows = 0;
  while (csv.Next()) {
    ++rows;
    EXPECT_TRUE(fs::exists(Out(std::string(csv.Cell(0))))) << csv.Cell(0);
    const std::string modality(csv.Cell(4));
    EXPECT_TRUE(modality == "HAV" || modality == "AAV" || modality == "HAO" || modality == "AAO");
    EXPECT_EQ(csv.Cell(6), "s1");
    // Framed like the speaker (the default): every file 320x256, the GRID video's 360x288
    // scaled to the avatar's height.
    EXPECT_EQ(csv.Cell(7), "320");
    EXPECT_EQ(csv.Cell(8), "256");
    EXPECT_EQ(csv.Cell(9), modality[0] == 'A' ? "speaker" : "camera");
    EXPECT_EQ(csv.Cell(10), "0.0");
  }
  EXPECT_EQ(rows, 2 * 4 * 4);
  EXPECT_EQ(result_->files, rows);
  // stimuli.json carries the segmentation and the measured SNRs.
  std::ifstream in(Out("stimuli.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["items"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const ItemResult& item = result_->items[i];
    EXPECT_DOUBLE_EQ(j["items"][i]["onset_s"].get<double>(), item.segmentation.onset_s);
    EXPECT_DOUBLE_EQ(j["items"][i]["gain"].get<double>(), item.gain);
    EXPECT_TRUE(j["items"][i]["conditions"][0]["snr_db"].is_null());
    EXPECT_NEAR(j["items"][i]["conditions"][1]["measured_snr_db"].get<double>(), -6.0, 0.1);
  }
  // The temporary folder is gone.
  for (const auto& e : fs::directory_iterator(dir_->path()))
    EXPECT_EQ(e.path().filename().string().find("partial"), std::string::npos);
}

TEST_F(GridStimuli, SnrOnTheSpeechPartBeforeEncoding) {
  for (const ItemResult& item : result_->items)
    for (const ConditionResult& c : item.conditions) {
      if (!c.snr) continue;
      const double snr =
          SnrDb(c.speech, c.noise, std::size_t(item.speech_first), std::size_t(item.speech_last));
      EXPECT_NEAR(snr, *c.snr, 0.1) << item.recording.item;
      EXPECT_NEAR(c.measured_snr_db, snr, 1e-9);
      // Reproducible: the stream is the one its seed gives.
      std::vector<float> again =
          NoiseAtSnr(c.speech, std::size_t(item.speech_first), std::size_t(item.speech_last),
                     *c.snr, c.seed, item.noise_bandwidth);
      ASSERT_EQ(again.size(), c.noise.size());
      double worst = 0.0;
      for (std::size_t k = 0; k < again.size(); ++k)
        worst = std::max(worst, double(std::fabs(again[k] - c.noise[k])));
      EXPECT_LT(worst, 1e-6) << "the noise is not the seed's stream";
      EXPECT_EQ(c.seed, NoiseSeed(1, item.recording.item, SnrName(c.snr)));
    }
  EXPECT_NE(result_->items[0].conditions[1].seed, result_->items[1].conditions[1].seed);
}

TEST_F(GridStimuli, OneSpeechLevelAndNoClipping) {
  double loudest = 0.0;
  for (const ItemResult& item : result_->items)
    for (const ConditionResult& c : item.conditions) {
      const double rms_dbfs = 10 * std::log10(MeanPower(c.speech, std::size_t(item.speech_first),
                                                        std::size_t(item.speech_last)));
      EXPECT_NEAR(rms_dbfs, result_->speech_rms_dbfs, 0.01) << item.recording.item;
      loudest = std::max(loudest, c.peak);
    }
  // The level is the loudest the limit allows: some file reaches it, none goes over.
  EXPECT_NEAR(loudest, 0.891, 1e-4);
  EXPECT_NE(result_->items[0].gain, result_->items[1].gain);
}

// The files as a listener gets them: AAC-decoded. The speech part's power must be the mixture's,
// and the noise (decoded minus the clean speech) must give the requested SNR; AAC's coding
// error adds to that noise, so the tolerance is wider than the 0.1 dB of the signals.
TEST_F(GridStimuli, SnrOfTheEncodedFiles) {
  constexpr double kPowerToleranceDb = 0.1, kSnrToleranceDb = 0.15;
  for (const ItemResult& item : result_->items)
    for (const ConditionResult& c : item.conditions) {
      const video::AudioTrack hav = Decode(c.files[0]);
      ASSERT_EQ(hav.sample_rate, item.sample_rate);
      ASSERT_GE(hav.samples.size(), std::size_t(item.speech_last));
      const auto first = std::size_t(item.speech_first), last = std::size_t(item.speech_last);
      std::vector<float> mixture(c.speech), residual(last);
      for (std::size_t k = 0; k < mixture.size(); ++k) mixture[k] += c.noise[k];
      for (std::size_t k = first; k < last; ++k) residual[k] = hav.samples[k] - c.speech[k];
      const double power_db =
          10 * std::log10(MeanPower(hav.samples, first, last) / MeanPower(mixture, first, last));
      const double file_snr = SnrDb(c.speech, residual, first, last);
      double peak = 0.0;
      for (float x : hav.samples) peak = std::max(peak, double(std::fabs(x)));
      std::printf(
          "%s %s: speech-part power %+.3f dB vs the mixture; SNR in the file %.3f dB; "
          "peak %.3f\n",
          item.recording.item.c_str(), SnrName(c.snr).c_str(), power_db, file_snr, peak);
      EXPECT_NEAR(power_db, 0.0, kPowerToleranceDb) << c.files[0];
      if (c.snr)
        EXPECT_NEAR(file_snr, *c.snr, kSnrToleranceDb) << c.files[0];
      else
        EXPECT_GT(file_snr, 25.0) << c.files[0] << ": the codec's own noise";
      EXPECT_LT(peak, 1.0) << c.files[0] << " clips";
      // Every modality of a condition carries the same sound (AAO: the farthest from HAV).
      EXPECT_EQ(Decode(c.files[3]).samples, hav.samples);
    }
}

struct Probe {
  int video_frames = 0;
  double video_s = 0, audio_s = 0;
};
Probe ProbeStreams(const fs::path& file) {
  Probe p;
  for (const char* stream : {"v:0", "a:0"}) {
    const video::ProgramResult r = video::RunProgram(
        {"ffprobe", "-v", "error", "-select_streams", stream, "-count_packets", "-show_entries",
         "stream=duration,nb_read_packets", "-of", "default=noprint_wrappers=1", file.string()});
    EXPECT_EQ(r.status, 0) << r.last_error_line;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      const auto eq = line.find('=');
      const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
      if (key == "duration") (stream[0] == 'v' ? p.video_s : p.audio_s) = std::stod(value);
      if (key == "nb_read_packets" && stream[0] == 'v') p.video_frames = std::stoi(value);
    }
  }
  return p;
}

TEST_F(GridStimuli, DurationsAreTheKeptInterval) {
  for (const ItemResult& item : result_->items) {
    const double frame = 1.0 / item.fps, kept = item.frame_count / item.fps;
    // The kept interval covers the speech and its margins (clamped to the recording).
    EXPECT_LE(item.cut_start_s(), std::max(0.0, item.segmentation.onset_s - 0.4) + 1e-9);
    EXPECT_GT(item.cut_start_s(), item.segmentation.onset_s - 0.4 - frame);
    EXPECT_GT(item.cut_end_s(), std::min(2.95, item.segmentation.offset_s + 0.4) - frame);
    for (const ConditionResult& c : item.conditions)
      for (const std::string& file : c.files) {
        const Probe p = ProbeStreams(Out(file));
        EXPECT_EQ(p.video_frames, item.frame_count) << file;
        EXPECT_NEAR(p.video_s, kept, frame) << file;
        EXPECT_NEAR(p.audio_s, kept, frame) << file;
      }
  }
}

double MeanAbsDiff(const Image& a, const Image& b) {
  double sum = 0.0;
  const std::size_t n = a.stride() * std::size_t(a.height());
  for (std::size_t i = 0; i < n; ++i) sum += std::abs(int(a.data()[i]) - int(b.data()[i]));
  return sum / double(n);
}

// The frames of a video, scaled to width x height when given (as the job scales the human
// videos framed like the speaker).
std::vector<Image> Frames(const fs::path& path, int width = 0, int height = 0) {
  video::SourceOptions o;
  o.path = path;
  auto source = video::VideoSource::Open(o);
  std::vector<Image> out;
  for (Frame f; source->Read(&f);) {
    if (width == 0 || (f.image.width() == width && f.image.height() == height)) {
      out.push_back(f.image);
      continue;
    }
    Image scaled(width, height, f.image.channels());
    cv::resize(video::AsMat(f.image), video::AsMat(scaled), cv::Size(width, height), 0, 0,
               height < f.image.height() ? cv::INTER_AREA : cv::INTER_CUBIC);
    out.push_back(std::move(scaled));
  }
  return out;
}

TEST_F(GridStimuli, HumanCutIsInSyncWithTheSource) {
  const ItemResult& item = result_->items[0];
  const ConditionResult& clear = item.conditions[0];
  ASSERT_FALSE(clear.snr);
  // Sound: the Clear HAV against the source's sound at the cut's start, by cross-correlation.
  const RecordingAudio source = AnalyseRecordingAudio(item.recording.video);
  const video::AudioTrack hav = Decode(clear.files[0]);
  const int max_lag = item.sample_rate / 50;  // +-20 ms
  int best_lag = 0;
  double best = -1e300;
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    double sum = 0.0;
    for (std::int64_t k = item.speech_first; k < item.speech_last; ++k) {
      const std::int64_t s = item.first_sample + k + lag;
      if (s >= 0 && s < std::int64_t(source.track.samples.size()))
        sum += double(hav.samples[std::size_t(k)]) * source.track.samples[std::size_t(s)];
    }
    if (sum > best) best = sum, best_lag = lag;
  }
  std::printf("audio lag of the cut against the source: %d samples (%.2f ms)\n", best_lag,
              1000.0 * best_lag / item.sample_rate);
  EXPECT_LE(std::abs(best_lag), item.sample_rate / 500) << "more than 2 ms off";

  // Pictures: frame k of the cut is frame first_frame + k of the source. Checked where the face
  // moves most, so that neighbouring frames differ.
  const std::vector<Image> cut = Frames(Out(clear.files[0]));
  ASSERT_FALSE(cut.empty());
  const std::vector<Image> src =
      Frames(item.recording.video, cut.front().width(), cut.front().height());
  ASSERT_EQ(int(cut.size()), item.frame_count);
  int k = 1;
  double motion = -1;
  for (int i = 1; i + 1 < item.frame_count; ++i) {
    const int s = item.first_frame + i;
    const double m = MeanAbsDiff(src[std::size_t(s)], src[std::size_t(s - 1)]) +
                     MeanAbsDiff(src[std::size_t(s)], src[std::size_t(s + 1)]);
    if (m > motion) motion = m, k = i;
  }
  const auto s = std::size_t(item.first_frame + k);
  const double same = MeanAbsDiff(cut[std::size_t(k)], src[s]);
  EXPECT_LT(same, MeanAbsDiff(cut[std::size_t(k)], src[s - 1]));
  EXPECT_LT(same, MeanAbsDiff(cut[std::size_t(k)], src[s + 1]));

  // The auditory-only human video is the rest frame throughout.
  const std::vector<Image> still = Frames(Out(clear.files[2]));
  ASSERT_EQ(int(still.size()), item.frame_count);
  EXPECT_LT(MeanAbsDiff(still.front(), src[std::size_t(item.rest_frame)]), 3.0);
  EXPECT_LT(MeanAbsDiff(still.front(), still.back()), 1.0);
  // And so is the auditory-only avatar (its rest pose), while the AV avatar moves.
  const std::vector<Image> avatar_still = Frames(Out(clear.files[3]));
  const std::vector<Image> avatar_moving = Frames(Out(clear.files[1]));
  ASSERT_EQ(int(avatar_still.size()), item.frame_count);
  ASSERT_EQ(int(avatar_moving.size()), item.frame_count);
  double still_change = 0.0, moving_change = 0.0;
  for (std::size_t i = 1; i < avatar_still.size(); ++i) {
    still_change = std::max(still_change, MeanAbsDiff(avatar_still[i], avatar_still[0]));
    moving_change = std::max(moving_change, MeanAbsDiff(avatar_moving[i], avatar_moving[0]));
  }
  EXPECT_LT(still_change, 0.5);
  EXPECT_GT(moving_change, 4 * still_change + 0.5);
  EXPECT_GE(item.rest_frame, item.first_frame);
  EXPECT_LE(item.rest_frame, int(std::floor(item.segmentation.onset_s * item.fps)));
}

// HAV and AAV framed alike: our tracker finds the avatar's eyes where it finds the speaker's, at
// the same distance apart (the median over the cut's frames of each).
TEST_F(GridStimuli, TheAvatarIsFramedLikeTheSpeaker) {
  ASSERT_NE(result_, nullptr);
  const ItemResult& item = result_->items[0];
  EXPECT_EQ(item.framing, "speaker");
  EXPECT_EQ(item.human_width, item.avatar_width);
  EXPECT_EQ(item.human_height, item.avatar_height);
  const auto eyes = [](const fs::path& video) {
    auto tracker = tracking::CreateFaceTracker({});
    std::vector<double> x, y, d;
    for (const Image& image : Frames(video)) {
      Frame frame;
      frame.image = image;
      const TrackRecord r = tracker->Track(frame);
      if (!r.success) continue;
      const Point2 a = r.landmarks[36], b = r.landmarks[45];
      x.push_back(0.5 * (a.x + b.x));
      y.push_back(0.5 * (a.y + b.y));
      d.push_back(std::hypot(b.x - a.x, b.y - a.y));
    }
    EXPECT_GT(x.size(), 10u) << video;
    return std::array<double, 3>{Median(x), Median(y), Median(d)};
  };
  const std::array<double, 3> human = eyes(Out(item.conditions[0].files[0]));
  const std::array<double, 3> avatar = eyes(Out(item.conditions[0].files[1]));
  std::printf(
      "eye midpoint and distance, px: speaker (%.1f, %.1f) %.1f, avatar (%.1f, %.1f) %.1f\n",
      human[0], human[1], human[2], avatar[0], avatar[1], avatar[2]);
  EXPECT_NEAR(avatar[0], human[0], 0.1 * human[2]);
  EXPECT_NEAR(avatar[1], human[1], 0.1 * human[2]);
  EXPECT_NEAR(avatar[2], human[2], 0.1 * human[2]);
}

// --audio-offset and --params-out: bbaf2n again, Clear and -6 dB, twice: the sound 200 ms
// later with jaw1 delayed 80 ms and lips2 halved, and the sound 100 ms earlier without
// manipulations.
class GridStimuliOffset : public ::testing::Test {
 protected:
  struct Run {
    double offset_s;
    StimuliResult result;
    fs::path out;
  };
  static void SetUpTestSuite() {
    const auto data = FindDataDir();
    if (!data || !fs::is_directory(*data / "grid/s1")) return;
    dir_ = new avp::testing::TempDir;
    const fs::path list = *dir_ / "list.csv";
    std::ofstream(list) << "video,consonant,vowel,item,speaker\n"
                        << (*data / "grid/s1/bbaf2n.mpg").string() << ",b,i,bbaf2n,s1\n";
    runs_ = new std::vector<Run>;
    for (const double offset : {0.200, -0.100}) {
      StimuliOptions options;
      options.snrs = {std::nullopt, -6.0};
      options.keep_signals = true;
      options.avatar.width = 160;
      options.avatar.height = 128;
      options.audio_offset_s = offset;
      options.write_params = true;
      if (offset > 0) {
        avatar::AddDelay(options.avatar.manipulations, "jaw1=80ms");
        avatar::AddScale(options.avatar.manipulations, "lips2=0.5");
      }
      const fs::path out = *dir_ / ("out" + std::to_string(runs_->size()));
      runs_->push_back({offset, MakeStimuli(list, out, options), out});
    }
  }
  static void TearDownTestSuite() {
    delete runs_;
    delete dir_;
    runs_ = nullptr;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!runs_) GTEST_SKIP() << "no ../shared/data/grid/s1 (set AVP_DATA_DIR)";
  }
  // The first sample of a file's sound above a fifth of its peak, in ms.
  static double OnsetMs(const fs::path& file) {
    const std::optional<video::AudioTrack> track = video::DecodeAudio(file);
    if (!track) throw std::runtime_error(file.string() + ": no audio");
    float peak = 0.0f;
    for (float x : track->samples) peak = std::max(peak, std::fabs(x));
    std::size_t k = 0;
    while (k < track->samples.size() && std::fabs(track->samples[k]) <= 0.2f * peak) ++k;
    return 1000.0 * double(k) / track->sample_rate;
  }

  static avp::testing::TempDir* dir_;
  static std::vector<Run>* runs_;
};
avp::testing::TempDir* GridStimuliOffset::dir_ = nullptr;
std::vector<GridStimuliOffset::Run>* GridStimuliOffset::runs_ = nullptr;

// Every file's sound moves by the offset against the picture (the unshifted files' onset as the
// reference: the same cut of the same recording), the picture does not, and the speech part
// (where the SNR is measured) moves with the sound.
TEST_F(GridStimuliOffset, TheSoundsOnsetMovesByTheOffsetInEveryFile) {
  const fs::path reference_dir = *dir_ / "reference";
  {
    StimuliOptions options;
    options.snrs = {std::nullopt};
    options.avatar.width = 160;
    options.avatar.height = 128;
    const fs::path list = *dir_ / "list.csv";
    const StimuliResult reference = MakeStimuli(list, reference_dir, options);
    ASSERT_EQ(reference.items.size(), 1u);
    const ItemResult& unshifted = reference.items[0];
    const double reference_onset = OnsetMs(reference_dir / unshifted.conditions[0].files[0]);
    for (const Run& run : *runs_) {
      const ItemResult& item = run.result.items[0];
      EXPECT_EQ(item.first_frame, unshifted.first_frame);
      EXPECT_EQ(item.frame_count, unshifted.frame_count);
      EXPECT_EQ(item.offset_samples, std::llround(run.offset_s * item.sample_rate));
      EXPECT_EQ(item.speech_first, unshifted.speech_first + item.offset_samples);
      EXPECT_EQ(item.speech_last, unshifted.speech_last + item.offset_samples);
      const ConditionResult& clear = item.conditions[0];
      for (const std::string& file : clear.files) {
        const double shift_ms = OnsetMs(run.out / file) - reference_onset;
        std::printf("--audio-offset %+.0f ms: %s's sound %+.2f ms against the unshifted one\n",
                    1000.0 * run.offset_s, file.c_str(), shift_ms);
        EXPECT_NEAR(shift_ms, 1000.0 * run.offset_s, 2.0) << file;
        // Still the kept interval: as many frames, and sound to the last of them.
        const Probe p = ProbeStreams(run.out / file);
        EXPECT_EQ(p.video_frames, item.frame_count) << file;
        EXPECT_NEAR(p.audio_s, item.frame_count / item.fps, 1.0 / item.fps) << file;
      }
      const ConditionResult& noisy = item.conditions[1];
      EXPECT_NEAR(SnrDb(noisy.speech, noisy.noise, std::size_t(item.speech_first),
                        std::size_t(item.speech_last)),
                  -6.0, 0.1);
      // The manifest says the offset of every file, to the sample.
      io::CsvReader csv(run.out / "manifest.csv");
      const std::size_t column = csv.Column("audio_offset_ms");
      int rows = 0;
      for (; csv.Next(); ++rows)
        EXPECT_NEAR(std::stod(std::string(csv.Cell(column))), 1000.0 * run.offset_s, 0.05);
      EXPECT_EQ(rows, 8);
      std::ifstream in(run.out / "stimuli.json");
      EXPECT_DOUBLE_EQ(nlohmann::json::parse(in)["audio_offset_s"].get<double>(), run.offset_s);
    }
  }
}

// ITEM_params.csv: the AAV clips' frames, the driven set the measured one with jaw1 two frames
// (80 ms) late and lips2 halved, everything else equal; without manipulations the two sets are
// equal. The table reads as a params table (its measured set).
TEST_F(GridStimuliOffset, TheParamsTableHasTheMeasuredAndTheDrivenValues) {
  for (const Run& run : *runs_) {
    const ItemResult& item = run.result.items[0];
    ASSERT_EQ(item.params_file, "bbaf2n_params.csv");
    const bool manipulated = run.offset_s > 0;
    io::CsvReader csv(run.out / item.params_file);
    std::vector<std::map<std::string, std::string>> rows;
    while (csv.Next()) {
      std::map<std::string, std::string>& row = rows.emplace_back();
      for (std::size_t c = 0; c < csv.header().size(); ++c)
        row[std::string(csv.header()[c])] = std::string(csv.Cell(c));
    }
    ASSERT_EQ(int(rows.size()), item.frame_count);
    EXPECT_EQ(rows[0]["frame"], "0");
    const auto number = [&](std::size_t i, const std::string& column) {
      return std::stod(rows[i].at(column));
    };
    double jaw = 0.0, lips2 = 0.0;
    int moved = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i]["success"], "1") << i;
      for (const std::string& channel : articulatory::AvatarChannelColumns()) {
        const std::string driven = "driven_" + channel;
        if (manipulated && (channel == "jaw1" || channel == "lips2" || channel == "tongue_jh"))
          continue;
        EXPECT_EQ(rows[i].at(driven), rows[i].at("measured_" + channel)) << driven << " " << i;
      }
      if (!manipulated) continue;
      EXPECT_EQ(rows[i]["driven_tongue_jh"], rows[i]["driven_jaw1"]);
      if (i >= 2)
        jaw = std::max(jaw, std::fabs(number(i, "driven_jaw1") - number(i - 2, "measured_jaw1")));
      lips2 =
          std::max(lips2, std::fabs(number(i, "driven_lips2") - 0.5 * number(i, "measured_lips2")));
      moved += rows[i]["driven_jaw1"] != rows[i]["measured_jaw1"];
    }
    if (manipulated) {
      std::printf(
          "params table: driven_jaw1 against measured_jaw1 two frames before: %.1e; "
          "driven_lips2 against half measured_lips2: %.1e; jaw1 moved on %d/%zu frames\n",
          jaw, lips2, moved, rows.size());
      EXPECT_EQ(jaw, 0.0);
      EXPECT_LE(lips2, 1e-4);
      EXPECT_GT(moved, int(rows.size()) / 2);
    }
    const std::vector<articulatory::ParamsRecord> back =
        articulatory::ReadParamsCsv(run.out / item.params_file);
    ASSERT_EQ(int(back.size()), item.frame_count);
    EXPECT_DOUBLE_EQ(back[1].parameters[articulatory::kJaw1], number(1, "measured_jaw1"));
    std::ifstream in(run.out / "stimuli.json");
    EXPECT_EQ(nlohmann::json::parse(in)["items"][0]["params_file"], item.params_file);
  }
}

// An offset that would move the speech out of its clip (past the 400 ms margin) is refused, on
// one line, and leaves no folder.
TEST_F(GridStimuliOffset, AnOffsetBeyondTheMarginIsRefused) {
  StimuliOptions options;
  options.snrs = {std::nullopt};
  options.audio_offset_s = 0.6;
  const fs::path out = *dir_ / "refused";
  const std::string error =
      avp::testing::ErrorOf([&] { MakeStimuli(*dir_ / "list.csv", out, options); });
  EXPECT_NE(error.find("list.csv:2: "), std::string::npos) << error;
  EXPECT_NE(error.find("the audio offset of 600 ms moves the speech out of its clip"),
            std::string::npos)
      << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace avp::stimuli
