// The generic prior: pooled from talkers, blended with a speaker's own statistics, and what it
// buys a short clip that never made some of the movements.
#include "avpuppet/articulatory/generic_prior.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/articulatory/testing/synthetic_face.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::articulatory {
namespace {

using avp::testing::ErrorOf;
using avp::testing::TempDir;
using testing::Observed;
using testing::SyntheticFrame;
using testing::SyntheticSequence;

GenericPrior ThreeTalkers() {
  std::vector<TalkerShapes> talkers;
  for (unsigned seed : {11u, 12u, 13u})
    talkers.push_back({"talker " + std::to_string(seed),
                       {"synthetic"},
                       Observed(SyntheticSequence({.frames = 400, .seed = seed}))});
  return BuildGenericPrior(talkers);
}

// A 2 s clip in which the speaker only opens and closes the jaw: the lips never round and the
// brows never move, so a model of these frames alone cannot know those directions.
std::vector<Shape68> JawOnlyClip() {
  std::mt19937 random(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<Shape68> shapes;
  for (int i = 0; i < 50; ++i) {
    Shape68 shape = testing::Articulate({.jaw_drop = 6.0 * std::sin(0.4 * i)});
    for (Point2& p : shape.points)
      p = {2.0 * p.x + 320.0 + noise(random), 2.0 * p.y + 240.0 + noise(random)};
    shapes.push_back(shape);
  }
  return shapes;
}

// r between each fitted parameter and the truth on a full synthetic sequence.
Parameters FitCorrelations(const ArticulatoryModel& model) {
  const std::vector<SyntheticFrame> test = SyntheticSequence({.frames = 400, .seed = 21});
  std::vector<double> fitted[kParameterCount], truth[kParameterCount];
  for (const SyntheticFrame& f : test) {
    const ArticulatoryFit fit = FitShape(model, f.observed);
    const Parameters true_values = testing::TrueSigns(f.truth);
    for (int k = 0; k < kParameterCount; ++k) {
      fitted[k].push_back(fit.parameters[k]);
      truth[k].push_back(true_values[k]);
    }
  }
  Parameters r{};
  for (int k = 0; k < kParameterCount; ++k) r[k] = Correlation(fitted[k], truth[k]);
  return r;
}

TEST(GenericPrior, PoolsEachTalkerAboutTheirOwnMean) {
  const GenericPrior prior = ThreeTalkers();
  ASSERT_EQ(prior.talkers.size(), 3u);
  EXPECT_EQ(prior.talkers[0].frames, 400);
  EXPECT_EQ(prior.covariance.rows(), kCoordinateCount);
  EXPECT_TRUE(prior.covariance.isApprox(prior.covariance.transpose()));
  // The covariance is the mean of the talkers' own, each at unit speech variance, then at
  // their mean speech variance.
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(kCoordinateCount, kCoordinateCount);
  double variance = 0.0;
  for (unsigned seed : {11u, 12u, 13u}) {
    const Eigen::MatrixXd c =
        HeadFrameStatistics(Observed(SyntheticSequence({.frames = 400, .seed = seed})), 4.0)
            .covariance;
    sum += c / SpeechVariance(c);
    variance += SpeechVariance(c) / 3.0;
  }
  EXPECT_TRUE(prior.covariance.isApprox(sum / 3.0 * variance, 1e-9));
  EXPECT_NEAR(SpeechVariance(prior.covariance), variance, 1e-9 * variance);
  EXPECT_NE(prior.Describe().find("3 talkers, 1200 frames"), std::string::npos) << prior.Describe();
}

TEST(GenericPrior, LendsItsDirectionsAtTheSpeakersAmplitude) {
  // A speaker who moves half as much as the talkers of the prior: a model adapted from a prior
  // of many frames is the prior's, at the speaker's speech variance.
  GenericPrior prior = ThreeTalkers();
  prior.strength = 1e9;
  std::vector<Shape68> shapes = Observed(SyntheticSequence({.frames = 300, .seed = 3}));
  const ShapeStatistics own = HeadFrameStatistics(shapes, 4.0);
  const ArticulatoryModel adapted = AdaptModel(prior, shapes, {});
  ShapeStatistics expected = own;
  expected.covariance =
      prior.covariance * SpeechVariance(own.covariance) / SpeechVariance(prior.covariance);
  const ArticulatoryModel from_prior = ModelFromStatistics(expected, {});
  EXPECT_TRUE(adapted.loadings.isApprox(from_prior.loadings, 1e-6));
}

TEST(GenericPrior, AtStrengthZeroTheSpeakerAloneDecides) {
  GenericPrior prior = ThreeTalkers();
  prior.strength = 0.0;
  const std::vector<Shape68> shapes = Observed(SyntheticSequence({.frames = 300, .seed = 3}));
  const ArticulatoryModel alone = TrainModel(shapes, {});
  const ArticulatoryModel adapted = AdaptModel(prior, shapes, {});
  EXPECT_TRUE(adapted.loadings.isApprox(alone.loadings, 1e-9));
  EXPECT_TRUE(adapted.mean.isApprox(alone.mean, 1e-12));
  EXPECT_NE(adapted.provenance.adapted_from.find("generic prior"), std::string::npos);
  EXPECT_TRUE(alone.provenance.adapted_from.empty());
}

TEST(GenericPrior, GivesAShortClipTheMovementsItNeverMade) {
  const std::vector<Shape68> clip = JawOnlyClip();
  const Parameters alone = FitCorrelations(TrainModel(clip, {}));
  const Parameters adapted = FitCorrelations(AdaptModel(ThreeTalkers(), clip, {}));
  // Measured: alone 0.84 0.57 0.57 0.72 0.85; adapted 0.99 0.96 0.95 0.98 0.99. Alone, the
  // lip and brow components are whatever the clip's noise was, and that noise leaks into jaw1;
  // the prior knows every direction.
  double alone_mean = 0.0;
  for (int k = 0; k < kParameterCount; ++k) {
    SCOPED_TRACE(std::string(kParameterNames[k]));
    EXPECT_GT(adapted[k], 0.93);
    EXPECT_GT(adapted[k], alone[k] + 0.1);
    alone_mean += alone[k] / kParameterCount;
  }
  EXPECT_LT(alone_mean, 0.8);
}

TEST(GenericPrior, AutoAdaptsOnlyShortInputs) {
  const GenericPrior prior = ThreeTalkers();
  const std::vector<Shape68> short_clip = JawOnlyClip();
  EXPECT_FALSE(
      CalibrateSpeaker(short_clip, {}, {PriorUse::kAuto, &prior}).provenance.adapted_from.empty());
  EXPECT_TRUE(
      CalibrateSpeaker(short_clip, {}, {PriorUse::kNever, &prior}).provenance.adapted_from.empty());
  const std::vector<Shape68> long_input =
      Observed(SyntheticSequence({.frames = kAdaptBelowFrames, .seed = 4}));
  EXPECT_TRUE(
      CalibrateSpeaker(long_input, {}, {PriorUse::kAuto, &prior}).provenance.adapted_from.empty());
  EXPECT_FALSE(CalibrateSpeaker(long_input, {}, {PriorUse::kAlways, &prior})
                   .provenance.adapted_from.empty());
  // With the prior a handful of frames is enough; alone it is not.
  const std::vector<Shape68> five(short_clip.begin(), short_clip.begin() + kMinAdaptFrames);
  EXPECT_NO_THROW(CalibrateSpeaker(five, {}, {PriorUse::kAlways, &prior}));
  EXPECT_THROW(CalibrateSpeaker(five, {}, {PriorUse::kNever, &prior}), std::invalid_argument);
}

TEST(GenericPrior, FileRoundTripsAndTheModelRemembersItsPrior) {
  TempDir dir;
  GenericPrior prior = ThreeTalkers();
  prior.strength = 120.0;
  prior.rebuild = "avpuppet train-prior a b c -o prior.json";
  SavePrior(dir / "prior.json", prior);
  EXPECT_TRUE(IsPriorFile(dir / "prior.json"));
  const GenericPrior back = LoadPrior(dir / "prior.json");
  EXPECT_EQ(back.strength, 120.0);
  EXPECT_EQ(back.rebuild, prior.rebuild);
  ASSERT_EQ(back.talkers.size(), 3u);
  EXPECT_EQ(back.talkers[2].name, "talker 13");
  // Six significant digits.
  EXPECT_TRUE(back.covariance.isApprox(prior.covariance, 1e-5));
  EXPECT_TRUE(back.covariance.isApprox(back.covariance.transpose(), 0.0));

  const ArticulatoryModel model = AdaptModel(back, JawOnlyClip(), {});
  SaveModel(dir / "model.json", model);
  EXPECT_FALSE(IsPriorFile(dir / "model.json"));
  EXPECT_EQ(LoadModel(dir / "model.json").provenance.adapted_from, model.provenance.adapted_from);
  // Each file read as the other kind says which it is.
  EXPECT_NE(ErrorOf([&] { LoadModel(dir / "prior.json"); }).find("a generic prior"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadPrior(dir / "model.json"); }).find("not a generic prior"),
            std::string::npos);
}

TEST(GenericPrior, BadFilesGiveClearErrors) {
  const nlohmann::json good = nlohmann::json::parse(PriorToJson(ThreeTalkers()));
  const auto error = [](const nlohmann::json& j) {
    return ErrorOf([&] { PriorFromJson(j.dump(), "p.json"); });
  };
  EXPECT_NE(ErrorOf([] { PriorFromJson("{", "p.json"); }).find("p.json: not valid JSON"),
            std::string::npos);
  nlohmann::json bad = good;
  bad["covariance_upper"][0].push_back(1.0);
  EXPECT_NE(error(bad).find("p.json: covariance_upper row 0 must hold 136"), std::string::npos)
      << error(bad);
  bad = good;
  bad["covariance_upper"][5][0] = -1.0;
  EXPECT_NE(error(bad).find("negative variance in row 5"), std::string::npos) << error(bad);
  bad = good;
  bad["talkers"] = nlohmann::json::array();
  EXPECT_NE(error(bad).find("talkers must be a non-empty array"), std::string::npos);
  bad = good;
  bad["version"] = 2;
  EXPECT_NE(error(bad).find("version 2 is not supported"), std::string::npos);
  bad = good;
  bad["strength_frames"] = -3;
  EXPECT_NE(error(bad).find("strength_frames must be >= 0"), std::string::npos);
  EXPECT_FALSE(IsPriorFile("/no/such/prior.json"));
}

TEST(GenericPrior, BuiltInPriorIsOfManyTalkersAndSaysHowItWasBuilt) {
  const GenericPrior& prior = BuiltInPrior();
  EXPECT_GE(prior.talkers.size(), 8u);
  EXPECT_EQ(prior.rebuild.rfind("avpuppet train-prior ", 0), 0u) << prior.rebuild;
  EXPECT_GT(prior.covariance.trace(), 0.0);
}

}  // namespace
}  // namespace avp::articulatory
