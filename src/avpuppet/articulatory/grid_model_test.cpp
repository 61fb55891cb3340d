// The articulatory model on real speech: GRID talker s1, 60 clips (4500 frames, close to the
// paper's 3751), tracked here with the default tracker.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/eval/closure_eval.h"
#include "avpuppet/io/grid_align.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::articulatory {
namespace {

namespace fs = std::filesystem;

class GridS1 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto data = FindDataDir();
    if (!data || !fs::is_directory(*data / "grid/s1")) return;
    std::vector<fs::path> aligns;
    for (const auto& e : fs::directory_iterator(*data / "grid/s1"))
      if (e.path().extension() == ".align") aligns.push_back(e.path());
    std::sort(aligns.begin(), aligns.end());
    clips_ = new std::vector<eval::AlignedClip>;
    auto tracker = tracking::CreateFaceTracker({});
    std::vector<Shape68> shapes;
    for (const fs::path& align : aligns) {
      fs::path video = align;
      video.replace_extension(".mpg");
      video::SourceOptions source;
      source.path = video.string();
      auto stream = tracking::OpenSource(source, true);
      eval::AlignedClip& clip = clips_->emplace_back();
      clip.name = align.stem().string();
      clip.words = io::ReadGridAlign(align);
      clip.track = tracking::TrackSource(*stream, *tracker).records;
      for (const TrackRecord& r : clip.track)
        if (r.success) shapes.push_back(r.landmarks);
    }
    model_ = new ArticulatoryModel(TrainModel(shapes, {.speaker = "GRID s1"}));
    std::printf("%s", FormatVarianceReport(*model_).c_str());
  }
  static void TearDownTestSuite() {
    delete clips_;
    delete model_;
  }
  void SetUp() override {
    if (!model_) GTEST_SKIP() << "shared data (grid/s1) not found";
  }
  static std::vector<eval::AlignedClip>* clips_;
  static ArticulatoryModel* model_;
};
std::vector<eval::AlignedClip>* GridS1::clips_ = nullptr;
ArticulatoryModel* GridS1::model_ = nullptr;

TEST_F(GridS1, FiveParametersExplainMostOfTheSpeechMovement) {
  EXPECT_GT(model_->provenance.frames, 4400);
  double speech = 0, rotation = 0;
  for (double share : model_->variance.share) speech += share;
  for (double share : model_->variance.rotation_share) rotation += share;
  // Measured: 59 % of the variance left by the 2D similarity (paper: 73 %, whose 27 % residual
  // held its talker's out-of-plane rotation); s1 turns and nods (35 % here), and of the rest the
  // five parameters take 90 %.
  EXPECT_GT(speech, 0.5);
  EXPECT_GT(speech / (1.0 - rotation), 0.85);
  EXPECT_LT(model_->variance.residual_share, 0.1);
  // The jaw moves most, as in the paper (35.2 % there, 44 % here).
  for (int k = 1; k < kParameterCount; ++k)
    EXPECT_GT(model_->variance.share[kJaw1], 3.0 * model_->variance.share[k]);
}

TEST_F(GridS1, Jaw1FollowsTheInnerLipOpening) {
  std::vector<double> jaw, opening;
  for (const eval::AlignedClip& clip : *clips_)
    for (const TrackRecord& r : clip.track) {
      if (!r.success) continue;
      const ArticulatoryFit fit = FitShape(*model_, r.landmarks);
      jaw.push_back(fit.parameters[kJaw1]);
      opening.push_back(InnerLipOpening(ToHeadFrame(r.landmarks, fit.head_to_image)));
    }
  double mj = 0, mo = 0;
  for (std::size_t i = 0; i < jaw.size(); ++i) mj += jaw[i], mo += opening[i];
  mj /= static_cast<double>(jaw.size());
  mo /= static_cast<double>(jaw.size());
  double sjo = 0, sjj = 0, soo = 0;
  for (std::size_t i = 0; i < jaw.size(); ++i) {
    sjo += (jaw[i] - mj) * (opening[i] - mo);
    sjj += (jaw[i] - mj) * (jaw[i] - mj);
    soo += (opening[i] - mo) * (opening[i] - mo);
  }
  // Measured 0.62: positive (opening the jaw opens the lips) and strong, not 1, because the
  // lips also close with the jaw open (bilabials: lips2) and round.
  EXPECT_GT(sjo / std::sqrt(sjj * soo), 0.5);
}

TEST_F(GridS1, LipsCloseOnBilabialsAndRarelyElsewhere) {
  const eval::ClosureReport report = eval::EvaluateClosures(*model_, *clips_);
  std::printf("%s", eval::FormatClosureReport(report).c_str());
  // Measured on these 60 clips: 94 % of 84 bilabial words closed, 30 % of 232 other words
  // (mostly /r/, /w/ and /u/ words, whose rounded lips leave a small opening), AUC 0.89;
  // the raw landmarks: 89 %, 41 %, AUC 0.80.
  EXPECT_GT(report.model.HitRate(), 0.85);
  EXPECT_LT(report.model.FalseRate(), 0.40);
  EXPECT_GT(report.model.auc, 0.84);
  // The model is worth having: better than the raw inner-lip distance by both measures.
  EXPECT_LT(report.model.FalseRate(), report.raw.FalseRate());
  EXPECT_GT(report.model.auc, report.raw.auc + 0.04);
}

TEST_F(GridS1, ModelFileRoundTrip) {
  const std::string text = ModelToJson(*model_);
  const ArticulatoryModel back = ModelFromJson(text);
  EXPECT_EQ(back.loadings, model_->loadings);
  EXPECT_EQ(back.provenance.speaker, "GRID s1");
}

}  // namespace
}  // namespace avp::articulatory
