// The paper's tracker: an Active Shape Model (Cootes et al. 1995; multi-resolution search and 2D
// profiles as in Milborrow & Nicolls' STASM, 2008).
//
// Everything happens in a canonical frame: the image is warped by the similarity that takes the
// current shape estimate onto the model's mean shape, outer eye corners kCanonicalEyes pixels
// apart, and then halved per pyramid level. There,
//  - the shape model is the Procrustes-aligned training shapes' mean and principal modes; a
//    shape is constrained to +-bound SD per mode;
//  - each landmark at each level has a profile model: 1D (the normalised intensity derivative
//    along the contour's normal, 13 samples) or 2D (the normalised x and y gradients in a 7x7
//    square). A candidate position's profile is scored by its Mahalanobis distance to the mean
//    profile (2D: a low-rank-plus-isotropic covariance, so the 98-dimensional distance costs
//    little).
// Search, per level from coarse to fine: move every landmark to its best-scoring candidate
// within the search range, constrain the result with the shape model, repeat until few points
// move; the result seeds the next level.
#pragma once

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "avpuppet/core/types.h"

namespace avp::landmarks {

enum class ProfileKind { k1D, k2D };
const char* ProfileName(ProfileKind kind);  // "1d", "2d"
// Throws std::invalid_argument for anything but "1d" or "2d".
ProfileKind ParseProfile(const std::string& name);

inline constexpr double kCanonicalEyes = 100.0;  // outer eye corners apart at level 0, px
inline constexpr int kCanonicalSize = 256;       // level-0 canvas, px

// One landmark's profile model at one level.
struct ProfileModel {
  Eigen::VectorXf mean;
  // 1D: the full inverse covariance. 2D: the leading eigenvectors (rows) and eigenvalues of the
  // covariance, and the mean of the remaining eigenvalues (the isotropic rest).
  Eigen::MatrixXf inverse_covariance;
  Eigen::MatrixXf eigenvectors;
  Eigen::VectorXf eigenvalues;
  float rest_variance = 1.0f;
};

struct AsmModel {
  static constexpr int kFormatVersion = 1;
  ProfileKind profile = ProfileKind::k2D;
  int levels = 3;
  int profile_half = 6;    // 1D: samples on each side; 2D: half the square's side (3 -> 7x7)
  int search_half = 3;     // candidate offsets on each side, px at the level
  double bound = 3.0;      // SD per shape mode
  int max_iterations = 6;  // per level
  // Shape model, canonical level-0 coordinates (x0, y0, x1, ...): mean, modes (columns), their
  // variances.
  Eigen::VectorXd mean;
  Eigen::MatrixXd modes;
  Eigen::VectorXd variances;
  // The mean shape in the unit square of the face detector's box (dlib's HOG convention, as
  // the ERT model's): where search starts from a box.
  std::array<Point2, kLandmarkCount> box_mean{};
  // profiles[level][landmark]
  std::vector<std::vector<ProfileModel>> profiles;
  int training_shapes = 0;

  int ProfileSize() const;  // descriptor length
};

// Binary file: "AVPASM" magic, version, then the fields above. Throws std::runtime_error naming
// the file for a missing, truncated or foreign file or a newer version.
void SaveAsmModel(const std::filesystem::path& path, const AsmModel& model);
AsmModel LoadAsmModel(const std::filesystem::path& path);

// Where the search starts for a face in `box`.
Shape68 ShapeInBox(const AsmModel& model, const Box& box);
// The box whose placement of box_mean best fits `shape` (scale and translation).
Box AsmBoxFromShape(const AsmModel& model, const Shape68& shape);

// Searches `image` (BGR or grey) for the face starting from `start` (image pixels), from the
// coarsest level down, or from `first_level` (0 = finest) when the start is already close, as
// when tracking from the previous frame.
Shape68 AsmSearch(const AsmModel& model, const Image& image, const Shape68& start,
                  int first_level = -1);

struct AsmTrainingOptions {
  ProfileKind profile = ProfileKind::k2D;
  int levels = 3;
  double variance_kept = 0.98;  // shape modes up to this share of the variance
  int max_modes = 40;
  int eigen_rank = 24;  // 2D profiles: covariance eigenvectors kept
  // The unit-box mean shape of the detector convention (the ERT model's MeanShape()).
  std::array<Point2, kLandmarkCount> detector_box_mean{};
};

// Trains on annotated images: `shapes` are the annotations (image pixels) and load(i) returns
// image i (BGR or grey), asked for one at a time so the training set need not fit in memory.
// Throws std::invalid_argument for fewer than 10 shapes.
AsmModel TrainAsm(const std::vector<Shape68>& shapes, const std::function<Image(int)>& load,
                  const AsmTrainingOptions& options);

}  // namespace avp::landmarks
