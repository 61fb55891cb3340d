// The speaker's articulatory model (Gibert et al. 2013, section 2.2, after Badin et al. 2002):
// from 68 landmarks to five speech parameters with a fixed meaning, learnt by guided PCA.
//
// Training: every shape is brought into the head frame by the similarity that best aligns its
// stable points (head_pose.h) to their Procrustes mean; the mean shape is removed; then, in
// this order and each on the residual of the one before, the first principal component of a
// subset of points gives a parameter, and the regression of *all* coordinates on it gives its
// effect on the whole shape (so opening the jaw also lowers the lower lip):
//   jaw1    jaw line (points 4-12)        positive opens the jaw
//   lips1   all lip points (48-67)        positive rounds (narrows) the lips
//   lips2   lower lip (55-59, 65-67)      positive closes the lips
//   lips3   upper lip (49-53, 61-63)      positive raises the upper lip
//   eyebrow brows (17-26)                 positive raises the brows
// Parameters are in standard deviations of the training data. The signs are fixed by these
// geometric tests on the loadings, the same for every speaker.
//
// Head-frame units: the mean shape's outer eye corners (36, 45) are kHeadCanthalWidth apart,
// on a horizontal line, x right, y down, origin at the mean of the stable points.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "avpuppet/articulatory/head_pose.h"
#include "avpuppet/core/types.h"

namespace avp::articulatory {

inline constexpr int kParameterCount = 5;
inline constexpr std::array<std::string_view, kParameterCount> kParameterNames = {
    "jaw1", "lips1", "lips2", "lips3", "eyebrow"};
enum Parameter : int { kJaw1 = 0, kLips1 = 1, kLips2 = 2, kLips3 = 3, kEyebrow = 4 };

inline constexpr double kHeadCanthalWidth = 100.0;
inline constexpr int kCoordinateCount = 2 * kLandmarkCount;  // x0, y0, x1, y1, ...

// The landmark subsets the guided PCA steps run on, in step order.
std::span<const int> ParameterPoints(Parameter parameter);

using Parameters = std::array<double, kParameterCount>;

// Out-of-plane head rotation, which a 2D similarity cannot remove: turning (yaw) and nodding
// (pitch) move the nose ridge against the eye corners. The model takes them out first, by the
// same guided PCA on the nose ridge (x coordinates for yaw, then y for pitch), so that they do
// not leak into the speech parameters. In SD units; positive yaw moves the nose tip to image
// right, positive pitch moves it down.
inline constexpr int kRotationCount = 2;
inline constexpr std::array<std::string_view, kRotationCount> kRotationNames = {"head_yaw",
                                                                                "head_pitch"};
enum RotationComponent : int { kYaw = 0, kPitch = 1 };
inline constexpr std::array<int, 4> kNoseRidgePoints = {
    landmark::kNoseRidgeFirst, landmark::kNoseRidgeFirst + 1, landmark::kNoseRidgeFirst + 2,
    landmark::kNoseRidgeLast};
using Rotation = std::array<double, kRotationCount>;
// How far the nose tip stands in front of the outer eye corners, head units (about 35 mm for
// a 90 mm canthal width): turns the nose tip's shift into approximate rotation angles.
inline constexpr double kNoseTipDepth = 100.0 * 35.0 / 90.0;

struct VarianceReport {
  double total_variance = 0.0;              // mean squared head-frame deviation per frame, units^2
  Rotation rotation_share{};                // the head rotation components' share of total_variance
  Parameters share{};                       // each parameter's share of total_variance
  double residual_share = 0.0;              // 1 - sum(rotation_share) - sum(share)
  std::vector<double> residual_components;  // shares of the residual taken by its first PCs
};

struct TrainingProvenance {
  std::string speaker;              // free text, e.g. "GRID s1"
  std::vector<std::string> inputs;  // what the frames came from
  int frames = 0;                   // frames the model was fitted to
  int frames_rejected = 0;          // outliers dropped (see TrainingOptions)
  std::string created;              // ISO 8601 UTC
  std::string adapted_from;         // empty, or the prior it was adapted from (generic_prior.h)
};

struct ArticulatoryModel {
  static constexpr int kFormatVersion = 1;

  TrainingProvenance provenance;
  Eigen::VectorXd mean;                                             // kCoordinateCount, head frame
  Eigen::Matrix<double, Eigen::Dynamic, kParameterCount> loadings;  // kCoordinateCount x 5
  Eigen::Matrix<double, Eigen::Dynamic, kRotationCount> rotation_loadings;  // x 2
  VarianceReport variance;

  Shape68 MeanShape() const;
  // The head-frame shape the parameters alone describe (the paper's "gold standard").
  Shape68 Reconstruct(const Parameters& parameters) const;
  // The same turned by the head rotation and placed in the image.
  Shape68 Reconstruct(const Parameters& parameters, const Rotation& rotation,
                      const Similarity2& head_to_image) const;
  // Approximate pitch and yaw in radians (camera axes x right, y down, z forward) from the nose
  // tip's shift that `rotation` describes and kNoseTipDepth. Not the params table's pose (that
  // is FitHeadPose's): the components are scores about the speaker's mean pose, and on tracked
  // faces this reads turns 1.6-2.2 times too large (docs/measurements.md, issue 16).
  std::pair<double, double> RotationAngles(const Rotation& rotation) const;
  // Derivative of the head-frame inner-lip opening (mean of 67-61, 66-62, 65-63 in y) with
  // respect to each parameter, and its value at the mean: the opening is linear in the
  // parameters.
  double MeanInnerLipOpening() const;
  Parameters InnerLipOpeningGradient() const;
};

struct TrainingOptions {
  std::string speaker;
  std::vector<std::string> inputs;
  // Frames far from the rest are tracking failures, not speech: a frame whose head-frame
  // coordinates have an RMS robust z-score (|x - median| / SD estimated from the 10-90 %
  // quantile range, per coordinate over the training set) above this is dropped before the
  // PCA. Speech stays well below it (an ordinary frame scores about 1). 0 keeps every frame.
  double outlier_z = 4.0;
  int residual_components = 3;
};

// Throws std::invalid_argument for fewer than kMinTrainingFrames shapes or non-finite points.
inline constexpr int kMinTrainingFrames = 20;
ArticulatoryModel TrainModel(std::span<const Shape68> shapes, const TrainingOptions& options);

// What the guided PCA learns from: the head-frame mean shape and the covariance of the
// coordinates about it (divided by the frame count). TrainModel is
// ModelFromStatistics(HeadFrameStatistics(shapes, options.outlier_z), options); the generic
// prior (generic_prior.h) blends a speaker's covariance with the pooled one of many talkers.
struct ShapeStatistics {
  Eigen::VectorXd mean;        // kCoordinateCount
  Eigen::MatrixXd covariance;  // kCoordinateCount x kCoordinateCount
  int frames = 0;
  int frames_rejected = 0;  // outliers dropped (TrainingOptions::outlier_z)
};
// Generalised Procrustes on the stable points, then the outlier rule of TrainingOptions. The
// same errors as TrainModel (fewer than `min_frames` shapes, non-finite points).
ShapeStatistics HeadFrameStatistics(std::span<const Shape68> shapes, double outlier_z,
                                    int min_frames = kMinTrainingFrames);
// Throws std::invalid_argument for the wrong size, non-finite numbers or a subset that does not
// move.
ArticulatoryModel ModelFromStatistics(const ShapeStatistics& statistics,
                                      const TrainingOptions& options);

struct FitOptions {
  // Each parameter is kept within +-bound SD (a box constraint on the least-squares fit);
  // 0 or less: unbounded.
  double bound = 3.0;
  // Weight of a Gaussian prior N(0, 1) per parameter relative to the squared residual in head
  // units (a ridge term); 0: plain least squares.
  double prior_weight = 0.0;
  // Alternations of "rigid pose from the stable points" and "parameters from all points".
  int iterations = 3;
};

struct ArticulatoryFit {
  Similarity2 head_to_image;
  Rotation rotation{};
  Parameters parameters{};
  // RMS distance between the observed points and the model's reconstruction, head units
  // (percent of the outer eye corner distance).
  double rms_error = 0.0;
  bool clamped = false;  // some parameter hit the bound
};

// Least-squares fit of the model (rigid pose + parameters) to one observed shape.
ArticulatoryFit FitShape(const ArticulatoryModel& model, const Shape68& observed,
                         const FitOptions& options = {});

// The observed shape in the head frame (rigid motion removed).
Shape68 ToHeadFrame(const Shape68& observed, const Similarity2& head_to_image);

// Mean head-frame inner-lip opening of a shape: mean of y(67)-y(61), y(66)-y(62), y(65)-y(63).
double InnerLipOpening(const Shape68& head_shape);

}  // namespace avp::articulatory
