#include "avpuppet/articulatory/articulatory_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "avpuppet/articulatory/testing/synthetic_face.h"
#include "avpuppet/core/statistics.h"

namespace avp::articulatory {
namespace {

using testing::Observed;
using testing::SyntheticFrame;
using testing::SyntheticOptions;
using testing::SyntheticSequence;

class SyntheticModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    frames_ = new std::vector<SyntheticFrame>(SyntheticSequence({}));
    model_ = new ArticulatoryModel(TrainModel(Observed(*frames_), {.speaker = "synthetic"}));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete model_;
  }
  static std::vector<SyntheticFrame>* frames_;
  static ArticulatoryModel* model_;
};
std::vector<SyntheticFrame>* SyntheticModel::frames_ = nullptr;
ArticulatoryModel* SyntheticModel::model_ = nullptr;

TEST_F(SyntheticModel, FitRecoversEveryParameterWithItsSign) {
  // Fresh frames (another seed) the model never saw, 0.3 px noise at about 2 px per head unit.
  const std::vector<SyntheticFrame> test = SyntheticSequence({.frames = 600, .seed = 7});
  std::vector<double> fitted[kParameterCount], truth[kParameterCount];
  for (const SyntheticFrame& f : test) {
    const ArticulatoryFit fit = FitShape(*model_, f.observed);
    const Parameters true_values = testing::TrueSigns(f.truth);
    for (int k = 0; k < kParameterCount; ++k) {
      fitted[k].push_back(fit.parameters[k]);
      truth[k].push_back(true_values[k]);
    }
  }
  for (int k = 0; k < kParameterCount; ++k) {
    SCOPED_TRACE(std::string(kParameterNames[k]));
    // Positive, not just large: the signs are fixed by geometry. Not 1: the first principal
    // component of the lip points mixes rounding with the lower and upper lip movements that
    // also displace them (measured 0.96 for lips1, 0.98 for lips2 and lips3, 0.998 for jaw1
    // and eyebrow), as the guided PCA does on real data.
    EXPECT_GT(Correlation(fitted[k], truth[k]), 0.95);
  }
}

TEST_F(SyntheticModel, ParametersAreInStandardDeviations) {
  double sum[kParameterCount] = {}, sum2[kParameterCount] = {};
  for (const SyntheticFrame& f : *frames_) {
    const ArticulatoryFit fit = FitShape(*model_, f.observed, {.bound = 0.0});
    for (int k = 0; k < kParameterCount; ++k) {
      sum[k] += fit.parameters[k];
      sum2[k] += fit.parameters[k] * fit.parameters[k];
    }
  }
  const double n = static_cast<double>(frames_->size());
  for (int k = 0; k < kParameterCount; ++k) {
    SCOPED_TRACE(std::string(kParameterNames[k]));
    const double mean = sum[k] / n;
    EXPECT_NEAR(mean, 0.0, 0.05);
    EXPECT_NEAR(std::sqrt(sum2[k] / n - mean * mean), 1.0, 0.1);
  }
}

TEST_F(SyntheticModel, RigidMotionIsRemoved) {
  // The head frame is the model's, so its scale relative to the truth is one constant and the
  // roll is the true roll up to one constant offset.
  std::vector<double> ratio, roll_error;
  for (const SyntheticFrame& f : *frames_) {
    const ArticulatoryFit fit = FitShape(*model_, f.observed);
    ratio.push_back(fit.head_to_image.scale / f.head_to_image.scale);
    roll_error.push_back(fit.head_to_image.roll - f.head_to_image.roll);
  }
  const auto spread = [](const std::vector<double>& v) {
    double mean = 0, var = 0;
    for (double x : v) mean += x / static_cast<double>(v.size());
    for (double x : v) var += (x - mean) * (x - mean) / static_cast<double>(v.size());
    return std::sqrt(var);
  };
  EXPECT_LT(spread(ratio), 0.005);
  EXPECT_LT(spread(roll_error), 0.005);
}

TEST_F(SyntheticModel, VarianceReportAddsUpAndExplainsTheMotion) {
  double sum = model_->variance.residual_share;
  for (double share : model_->variance.rotation_share) sum += share;
  // No head rotation in the synthetic sequence: those components take only noise.
  EXPECT_LT(model_->variance.rotation_share[kYaw] + model_->variance.rotation_share[kPitch], 0.01);
  for (double share : model_->variance.share) {
    EXPECT_GT(share, 0.0);
    sum += share;
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  // Five sources and 0.3 px noise: almost everything is explained.
  EXPECT_LT(model_->variance.residual_share, 0.05);
  // The jaw moves most.
  EXPECT_GT(model_->variance.share[kJaw1], model_->variance.share[kLips1]);
  EXPECT_EQ(model_->provenance.frames, 1500);
}

TEST_F(SyntheticModel, ReconstructionDenoises) {
  double observed_error = 0, model_error = 0;
  for (const SyntheticFrame& f : SyntheticSequence({.frames = 600, .seed = 7})) {
    const ArticulatoryFit fit = FitShape(*model_, f.observed);
    const Shape68 clean = testing::Articulate(f.truth);
    const Shape68 rebuilt = model_->Reconstruct(fit.parameters, fit.rotation, fit.head_to_image);
    for (int i = 0; i < kLandmarkCount; ++i) {
      const Point2 truth = f.head_to_image.Apply(clean[i]);
      observed_error += std::hypot(f.observed[i].x - truth.x, f.observed[i].y - truth.y);
      model_error += std::hypot(rebuilt[i].x - truth.x, rebuilt[i].y - truth.y);
    }
  }
  // The rigid pose rests on 8 noisy points, which bounds the gain (measured 0.73).
  EXPECT_LT(model_error, 0.8 * observed_error);
}

TEST_F(SyntheticModel, BoundKeepsABadFramePlausible) {
  testing::TrueArticulation extreme;
  extreme.jaw_drop = 80.0;  // far beyond anything in training
  Shape68 observed = testing::Articulate(extreme);
  const ArticulatoryFit bounded = FitShape(*model_, observed);
  EXPECT_TRUE(bounded.clamped);
  EXPECT_NEAR(bounded.parameters[kJaw1], 3.0, 1e-9);
  for (double p : bounded.parameters) EXPECT_LE(std::abs(p), 3.0 + 1e-12);
  const ArticulatoryFit free = FitShape(*model_, observed, {.bound = 0.0});
  EXPECT_FALSE(free.clamped);
  EXPECT_GT(free.parameters[kJaw1], 5.0);
  // A prior pulls towards the mean.
  const ArticulatoryFit prior = FitShape(*model_, observed, {.bound = 0.0, .prior_weight = 1e4});
  EXPECT_LT(prior.parameters[kJaw1], free.parameters[kJaw1]);
}

TEST_F(SyntheticModel, InnerLipOpeningIsLinearInTheParameters) {
  const Parameters p = {1.0, -0.5, 0.8, 0.3, -1.2};
  double predicted = model_->MeanInnerLipOpening();
  const Parameters gradient = model_->InnerLipOpeningGradient();
  for (int k = 0; k < kParameterCount; ++k) predicted += gradient[k] * p[k];
  EXPECT_NEAR(InnerLipOpening(model_->Reconstruct(p)), predicted, 1e-9);
  EXPECT_GT(gradient[kJaw1], 0.0);   // opening the jaw opens the lips
  EXPECT_LT(gradient[kLips2], 0.0);  // lips2 closes them
}

TEST(HeadRotation, IsSeparatedFromSpeechAndMeasured) {
  // Turning and nodding by 0.08 rad (4.6 degrees) SD, peaks near 12 degrees: the 2D similarity
  // cannot remove it, the rotation components must. They are linear; at 0.15 rad SD the
  // projection's second-order terms outgrow the lip movements and lips2 is lost (measured).
  const std::vector<SyntheticFrame> train = SyntheticSequence({.rotation_sd = 0.08});
  const ArticulatoryModel model = TrainModel(Observed(train), {});
  const std::vector<SyntheticFrame> test =
      SyntheticSequence({.frames = 600, .rotation_sd = 0.08, .seed = 7});
  std::vector<double> fitted[kParameterCount], truth[kParameterCount];
  std::vector<double> pitch, true_pitch, yaw, true_yaw;
  for (const SyntheticFrame& f : test) {
    const ArticulatoryFit fit = FitShape(model, f.observed);
    const Parameters true_values = testing::TrueSigns(f.truth);
    for (int k = 0; k < kParameterCount; ++k) {
      fitted[k].push_back(fit.parameters[k]);
      truth[k].push_back(true_values[k]);
    }
    const auto [rx, ry] = model.RotationAngles(fit.rotation);
    pitch.push_back(rx);
    yaw.push_back(ry);
    true_pitch.push_back(f.pitch);
    true_yaw.push_back(f.yaw);
  }
  for (int k = 0; k < kParameterCount; ++k) {
    SCOPED_TRACE(std::string(kParameterNames[k]));
    EXPECT_GT(Correlation(fitted[k], truth[k]), 0.9);
  }
  EXPECT_GT(Correlation(pitch, true_pitch), 0.95);
  EXPECT_GT(Correlation(yaw, true_yaw), 0.95);
  // Angles in radians, with the sign of the camera axes, to within the nose-depth assumption.
  double slope_yaw = 0, slope_pitch = 0, norm_yaw = 0, norm_pitch = 0;
  for (std::size_t i = 0; i < yaw.size(); ++i) {
    slope_yaw += yaw[i] * true_yaw[i];
    norm_yaw += true_yaw[i] * true_yaw[i];
    slope_pitch += pitch[i] * true_pitch[i];
    norm_pitch += true_pitch[i] * true_pitch[i];
  }
  std::printf("rotation slopes: yaw %.3f pitch %.3f\n", slope_yaw / norm_yaw,
              slope_pitch / norm_pitch);
  EXPECT_NEAR(slope_yaw / norm_yaw, 1.0, 0.3);
  EXPECT_NEAR(slope_pitch / norm_pitch, 1.0, 0.3);
}

TEST(TrainModel, RejectsTooFewOrNonFiniteShapes) {
  std::vector<Shape68> few(5, testing::NeutralFace());
  EXPECT_THROW(TrainModel(few, {}), std::invalid_argument);
  std::vector<Shape68> shapes = Observed(SyntheticSequence({.frames = 50}));
  shapes[10][landmark::kLowerLipBottom].y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(TrainModel(shapes, {}), std::invalid_argument);
}

TEST(TrainModel, RejectsAFaceThatNeverMoves) {
  std::vector<Shape68> still(50, testing::NeutralFace());
  EXPECT_THROW(TrainModel(still, {}), std::invalid_argument);
}

TEST(TrainModel, DropsTrackingFailuresAsOutliers) {
  const std::vector<Shape68> clean = Observed(SyntheticSequence({.frames = 400}));
  std::vector<Shape68> shapes = clean;
  // A landmark tracker that slipped: the mouth points land on the nose.
  for (int f = 0; f < 400; f += 40)
    for (int i = landmark::kOuterLipFirst; i <= landmark::kInnerLipLast; ++i)
      shapes[static_cast<std::size_t>(f)][i].y -= 60.0;
  const ArticulatoryModel robust = TrainModel(shapes, {});
  EXPECT_EQ(robust.provenance.frames_rejected, 10);
  EXPECT_EQ(robust.provenance.frames, 390);
  const ArticulatoryModel naive = TrainModel(shapes, {.outlier_z = 0.0});
  EXPECT_EQ(naive.provenance.frames_rejected, 0);
  // Kept, the ten glitches take over a lip parameter; dropped, the model is the clean one's.
  const ArticulatoryModel reference = TrainModel(clean, {.outlier_z = 0.0});
  const double robust_error = (robust.loadings - reference.loadings).norm();
  const double naive_error = (naive.loadings - reference.loadings).norm();
  EXPECT_LT(robust_error, 0.1 * reference.loadings.norm());
  EXPECT_GT(naive_error, 3.0 * robust_error);
  // No clean frame is lost.
  EXPECT_EQ(TrainModel(clean, {}).provenance.frames_rejected, 0);
}

}  // namespace
}  // namespace avp::articulatory
