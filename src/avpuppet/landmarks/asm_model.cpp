#include "avpuppet/landmarks/asm_model.h"

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/core/message_text.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::landmarks {
namespace {

// Contour neighbours of each landmark (previous, next), for the 1D profiles' normals: the jaw,
// brows, nose bridge and nostrils are open curves, the eyes and lips closed ones.
std::array<std::pair<int, int>, kLandmarkCount> Neighbours() {
  std::array<std::pair<int, int>, kLandmarkCount> n{};
  const auto open = [&](int first, int last) {
    for (int i = first; i <= last; ++i)
      n[std::size_t(i)] = {std::max(first, i - 1), std::min(last, i + 1)};
  };
  const auto closed = [&](int first, int last) {
    const int count = last - first + 1;
    for (int i = first; i <= last; ++i)
      n[std::size_t(i)] = {first + (i - first + count - 1) % count,
                           first + (i - first + 1) % count};
  };
  using namespace landmark;
  open(kJawFirst, kJawLast), open(kRightBrowFirst, kRightBrowLast);
  open(kLeftBrowFirst, kLeftBrowLast), open(kNoseRidgeFirst, kNoseRidgeLast);
  open(kLowerNoseFirst, kLowerNoseLast);
  closed(kRightEyeFirst, kRightEyeLast), closed(kLeftEyeFirst, kLeftEyeLast);
  closed(kOuterLipFirst, kOuterLipLast), closed(kInnerLipFirst, kInnerLipLast);
  return n;
}

const std::array<std::pair<int, int>, kLandmarkCount> kNeighbours = Neighbours();

std::array<Point2, kLandmarkCount> Points(const Eigen::VectorXd& v) {
  std::array<Point2, kLandmarkCount> p{};
  for (int i = 0; i < kLandmarkCount; ++i) p[std::size_t(i)] = {v[2 * i], v[2 * i + 1]};
  return p;
}

Eigen::VectorXd Vector(const std::array<Point2, kLandmarkCount>& p) {
  Eigen::VectorXd v(2 * kLandmarkCount);
  for (int i = 0; i < kLandmarkCount; ++i)
    v[2 * i] = p[std::size_t(i)].x, v[2 * i + 1] = p[std::size_t(i)].y;
  return v;
}

std::array<Point2, kLandmarkCount> Apply(const Similarity2& s,
                                         const std::array<Point2, kLandmarkCount>& p) {
  std::array<Point2, kLandmarkCount> out{};
  for (std::size_t i = 0; i < p.size(); ++i) out[i] = s.Apply(p[i]);
  return out;
}

// The image in the canonical frame of `image_to_canonical`, grey, one float canvas per level.
struct Pyramid {
  std::vector<cv::Mat> grey;    // CV_32F
  std::vector<cv::Mat> dx, dy;  // 2D profiles: Sobel gradients
};

Pyramid BuildPyramid(const Image& image, const Similarity2& t, int levels, bool gradients) {
  const double c = t.scale * std::cos(t.roll), s = t.scale * std::sin(t.roll);
  const cv::Matx23d map(c, -s, t.tx, s, c, t.ty);
  cv::Mat warped;
  cv::warpAffine(video::AsMat(image), warped, map, cv::Size(kCanonicalSize, kCanonicalSize),
                 cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  if (warped.channels() == 3) cv::cvtColor(warped, warped, cv::COLOR_BGR2GRAY);
  Pyramid p;
  cv::Mat level;
  warped.convertTo(level, CV_32F);
  for (int l = 0; l < levels; ++l) {
    if (l > 0) cv::pyrDown(p.grey.back(), level);
    p.grey.push_back(level);
    if (gradients) {
      cv::Mat gx, gy;
      cv::Sobel(level, gx, CV_32F, 1, 0, 3);
      cv::Sobel(level, gy, CV_32F, 0, 1, 3);
      p.dx.push_back(gx);
      p.dy.push_back(gy);
    }
  }
  return p;
}

void Normalise(Eigen::Ref<Eigen::VectorXf> v) {
  const float sum = v.cwiseAbs().sum();
  if (sum > 1e-6f) v /= sum;
}

// 2D descriptor at integer position (x, y): the x and y gradients in the square, normalised.
void Descriptor2D(const Pyramid& p, int level, int x, int y, int half,
                  Eigen::Ref<Eigen::VectorXf> out) {
  const cv::Mat& gx = p.dx[std::size_t(level)];
  const cv::Mat& gy = p.dy[std::size_t(level)];
  int k = 0;
  for (int dy = -half; dy <= half; ++dy) {
    const int r = std::clamp(y + dy, 0, gx.rows - 1);
    const float* rx = gx.ptr<float>(r);
    const float* ry = gy.ptr<float>(r);
    for (int dx = -half; dx <= half; ++dx) {
      const int c = std::clamp(x + dx, 0, gx.cols - 1);
      out[k++] = rx[c];
      out[k++] = ry[c];
    }
  }
  Normalise(out);
}

float Bilinear(const cv::Mat& m, double x, double y) {
  x = std::clamp(x, 0.0, m.cols - 1.001);
  y = std::clamp(y, 0.0, m.rows - 1.001);
  const int x0 = int(x), y0 = int(y);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  return float((1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
               fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]));
}

// Intensity derivative along the normal at p, for offsets -reach..reach (level pixels).
std::vector<float> NormalDerivative(const cv::Mat& grey, Point2 p, Point2 normal, int reach) {
  std::vector<float> samples(std::size_t(2 * reach + 3));
  for (int t = -reach - 1; t <= reach + 1; ++t)
    samples[std::size_t(t + reach + 1)] = Bilinear(grey, p.x + t * normal.x, p.y + t * normal.y);
  std::vector<float> d(std::size_t(2 * reach + 1));
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = samples[i + 2] - samples[i];
  return d;
}

Point2 NormalAt(const std::array<Point2, kLandmarkCount>& shape, int i) {
  const auto [prev, next] = kNeighbours[std::size_t(i)];
  Point2 t = shape[std::size_t(next)] - shape[std::size_t(prev)];
  const double length = std::hypot(t.x, t.y);
  if (length < 1e-9) return {0.0, 1.0};
  return {-t.y / length, t.x / length};
}

// Buffers a search reuses for every candidate's Mahalanobis distance (thousands per frame),
// instead of two heap allocations each.
struct ProfileScratch {
  Eigen::VectorXf d, product;
};

double Mahalanobis(const ProfileModel& m, ProfileKind kind, const Eigen::VectorXf& x,
                   ProfileScratch& s) {
  s.d = x - m.mean;
  if (kind == ProfileKind::k1D) {
    s.product.noalias() = m.inverse_covariance * s.d;
    return s.d.dot(s.product);
  }
  s.product.noalias() = m.eigenvectors * s.d;
  const double rest = (s.d.squaredNorm() - s.product.squaredNorm()) / m.rest_variance;
  return rest + s.product.cwiseAbs2().cwiseQuotient(m.eigenvalues).sum();
}

// The constrained shape closest to `target` (canonical level-0 points): similarity + modes.
std::array<Point2, kLandmarkCount> Constrain(const AsmModel& m,
                                             const std::array<Point2, kLandmarkCount>& target) {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m.modes.cols());
  Similarity2 pose;
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Eigen::VectorXd x = m.mean + m.modes * b;
    const auto xp = Points(x);
    pose = FitSimilarity(xp, target);
    std::array<Point2, kLandmarkCount> back{};
    for (int i = 0; i < kLandmarkCount; ++i)
      back[std::size_t(i)] = pose.Invert(target[std::size_t(i)]);
    b = m.modes.transpose() * (Vector(back) - m.mean);
    for (Eigen::Index k = 0; k < b.size(); ++k) {
      const double limit = m.bound * std::sqrt(m.variances[k]);
      b[k] = std::clamp(b[k], -limit, limit);
    }
  }
  return Apply(pose, Points(m.mean + m.modes * b));
}

}  // namespace

const char* ProfileName(ProfileKind kind) { return kind == ProfileKind::k1D ? "1d" : "2d"; }

ProfileKind ParseProfile(const std::string& name) {
  if (name == "1d") return ProfileKind::k1D;
  if (name == "2d") return ProfileKind::k2D;
  throw std::invalid_argument("unknown ASM profile '" + name + "' (expected 1d or 2d)");
}

int AsmModel::ProfileSize() const {
  return profile == ProfileKind::k1D ? 2 * profile_half + 1
                                     : 2 * (2 * profile_half + 1) * (2 * profile_half + 1);
}

Shape68 ShapeInBox(const AsmModel& model, const Box& box) {
  Shape68 s;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const Point2 u = model.box_mean[std::size_t(i)];
    s[i] = {box.left + u.x * (box.width - 1), box.top + u.y * (box.height - 1)};
  }
  return s;
}

Box AsmBoxFromShape(const AsmModel& model, const Shape68& shape) {
  const ScaleTranslation st = FitScaleTranslation(model.box_mean, shape.points);
  return {st.translation.x, st.translation.y, st.scale + 1, st.scale + 1};
}

Shape68 AsmSearch(const AsmModel& m, const Image& image, const Shape68& start, int first_level) {
  const bool two_d = m.profile == ProfileKind::k2D;
  const auto mean = Points(m.mean);
  std::array<Point2, kLandmarkCount> image_shape = start.points;
  const int top = first_level < 0 ? m.levels - 1 : std::min(first_level, m.levels - 1);
  Eigen::VectorXf descriptor(m.ProfileSize());
  ProfileScratch scratch;
  for (int level = top; level >= 0; --level) {
    // A fresh canonical frame from the current estimate, so each level sees the face at the
    // scale and roll its profiles were trained at.
    const Similarity2 to_canonical = FitSimilarity(image_shape, mean);
    const Pyramid pyramid = BuildPyramid(image, to_canonical, level + 1, two_d);
    std::array<Point2, kLandmarkCount> shape = Apply(to_canonical, image_shape);
    const double f = std::ldexp(1.0, -level);  // level-0 -> level coordinates
    for (int iteration = 0; iteration < m.max_iterations; ++iteration) {
      std::array<Point2, kLandmarkCount> target{};
      int near = 0;
      for (int i = 0; i < kLandmarkCount; ++i) {
        const ProfileModel& pm = m.profiles[std::size_t(level)][std::size_t(i)];
        const Point2 p{shape[std::size_t(i)].x * f, shape[std::size_t(i)].y * f};
        double best = 1e30;
        Point2 best_p = p;
        int best_offset = 0;
        if (two_d) {
          const int cx = int(std::lround(p.x)), cy = int(std::lround(p.y));
          for (int oy = -m.search_half; oy <= m.search_half; ++oy)
            for (int ox = -m.search_half; ox <= m.search_half; ++ox) {
              Descriptor2D(pyramid, level, cx + ox, cy + oy, m.profile_half, descriptor);
              const double d = Mahalanobis(pm, m.profile, descriptor, scratch);
              if (d < best)
                best = d, best_p = {double(cx + ox), double(cy + oy)},
                best_offset = std::max(std::abs(ox), std::abs(oy));
            }
        } else {
          const Point2 n = NormalAt(shape, i);
          const std::vector<float> line = NormalDerivative(pyramid.grey[std::size_t(level)], p, n,
                                                           m.profile_half + m.search_half);
          for (int o = -m.search_half; o <= m.search_half; ++o) {
            for (int k = 0; k < descriptor.size(); ++k)
              descriptor[k] = line[std::size_t(o + m.search_half + k)];
            Normalise(descriptor);
            const double d = Mahalanobis(pm, m.profile, descriptor, scratch);
            if (d < best)
              best = d, best_p = {p.x + o * n.x, p.y + o * n.y}, best_offset = std::abs(o);
          }
        }
        near += best_offset <= 1;
        target[std::size_t(i)] = {best_p.x / f, best_p.y / f};
      }
      shape = Constrain(m, target);
      // STASM's test: stop once nearly every landmark's best match is at or next to it.
      if (near >= kLandmarkCount * 9 / 10) break;
    }
    for (int i = 0; i < kLandmarkCount; ++i)
      image_shape[std::size_t(i)] = to_canonical.Invert(shape[std::size_t(i)]);
  }
  Shape68 out;
  out.points = image_shape;
  return out;
}

namespace {

using CanonicalShape = std::array<Point2, kLandmarkCount>;

// Upright, with its outer eye corners kCanonicalEyes apart and its centroid at the canvas centre.
CanonicalShape NormaliseToCanvas(CanonicalShape p) {
  const Point2 a = p[landmark::kRightEyeOuterCorner], b = p[landmark::kLeftEyeOuterCorner];
  std::array<Point2, 2> from = {a, b};
  const double half = kCanonicalEyes / 2;
  std::array<Point2, 2> to = {Point2{-half, 0}, Point2{half, 0}};
  p = Apply(FitSimilarity(from, to), p);
  Point2 centroid;
  for (const Point2& q : p) centroid = centroid + q;
  centroid = (1.0 / kLandmarkCount) * centroid;
  for (Point2& q : p) q = q - centroid + Point2{kCanonicalSize / 2.0, kCanonicalSize / 2.0};
  return p;
}

// Generalised Procrustes: every shape aligned to the running mean, which NormaliseToCanvas keeps
// in the canvas. Returns the mean; `aligned` gets the shapes aligned to it.
CanonicalShape GeneralisedProcrustes(const std::vector<Shape68>& shapes,
                                     std::vector<Eigen::VectorXd>& aligned) {
  CanonicalShape mean = NormaliseToCanvas(shapes.front().points);
  aligned.assign(shapes.size(), Eigen::VectorXd());
  for (int iteration = 0; iteration < 6; ++iteration) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(2 * kLandmarkCount);
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      aligned[k] = Vector(Apply(FitSimilarity(shapes[k].points, mean), shapes[k].points));
      sum += aligned[k];
    }
    mean = NormaliseToCanvas(Points(sum / double(shapes.size())));
  }
  for (std::size_t k = 0; k < shapes.size(); ++k)
    aligned[k] = Vector(Apply(FitSimilarity(shapes[k].points, mean), shapes[k].points));
  return mean;
}

// PCA of the aligned shapes around m.mean: modes up to the variance share kept.
void FitShapeModes(const std::vector<Eigen::VectorXd>& aligned, const AsmTrainingOptions& options,
                   AsmModel& m) {
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(2 * kLandmarkCount, 2 * kLandmarkCount);
  for (const Eigen::VectorXd& a : aligned) covariance += (a - m.mean) * (a - m.mean).transpose();
  covariance /= double(aligned.size());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  const Eigen::VectorXd values = eigen.eigenvalues().reverse();
  const Eigen::MatrixXd vectors = eigen.eigenvectors().rowwise().reverse();
  int modes = 0;
  double kept = 0.0;
  while (modes < options.max_modes && modes < values.size() &&
         kept < options.variance_kept * values.sum())
    kept += values[modes++];
  m.modes = vectors.leftCols(modes);
  m.variances = values.head(modes);
}

// The detector-box convention: each annotation's box from the detector's unit-box mean shape,
// and the annotations averaged in their boxes.
CanonicalShape BoxMean(const std::vector<Shape68>& shapes, const AsmTrainingOptions& options) {
  if (std::all_of(options.detector_box_mean.begin(), options.detector_box_mean.end(),
                  [](const Point2& p) { return p.x == 0.0 && p.y == 0.0; }))
    throw std::invalid_argument("the detector's unit-box mean shape is needed (detector_box_mean)");
  CanonicalShape sum{}, mean{};
  for (const Shape68& s : shapes) {
    const ScaleTranslation st = FitScaleTranslation(options.detector_box_mean, s.points);
    for (int i = 0; i < kLandmarkCount; ++i)
      sum[std::size_t(i)] = sum[std::size_t(i)] + (1.0 / st.scale) * (s[i] - st.translation);
  }
  for (int i = 0; i < kLandmarkCount; ++i)
    mean[std::size_t(i)] = (1.0 / shapes.size()) * sum[std::size_t(i)];
  return mean;
}

// The sums of a landmark's profile descriptors and of their outer products, at one level. The
// descriptors are gathered into blocks of kBlock columns and added as one rank-k update each: a
// blocked product instead of one rank-1 update per image.
struct ProfileMoments {
  static constexpr Eigen::Index kBlock = 64;
  Eigen::VectorXd sum;
  Eigen::MatrixXd outer;    // lower triangle
  Eigen::MatrixXd pending;  // descriptor columns not yet in `outer`
  Eigen::Index filled = 0;

  explicit ProfileMoments(int size)
      : sum(Eigen::VectorXd::Zero(size)),
        outer(Eigen::MatrixXd::Zero(size, size)),
        pending(size, kBlock) {}

  void Add(const Eigen::VectorXd& d) {
    sum += d;
    pending.col(filled++) = d;
    if (filled == kBlock) Flush();
  }
  void Flush() {
    if (filled == 0) return;
    outer.selfadjointView<Eigen::Lower>().rankUpdate(pending.leftCols(filled));
    filled = 0;
  }
};

// The descriptors at the annotated points of every image, each in the canonical frame of its
// annotation, per level and landmark (index level * kLandmarkCount + landmark).
std::vector<ProfileMoments> ProfileMomentsOf(const std::vector<Shape68>& shapes,
                                             const std::function<Image(int)>& load,
                                             const CanonicalShape& mean, const AsmModel& m) {
  const int size = m.ProfileSize();
  std::vector<ProfileMoments> moments(std::size_t(m.levels) * kLandmarkCount, ProfileMoments(size));
  Eigen::VectorXf descriptor(size);
  const bool two_d = m.profile == ProfileKind::k2D;
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const Image image = load(int(k));
    const Similarity2 to_canonical = FitSimilarity(shapes[k].points, mean);
    const Pyramid pyramid = BuildPyramid(image, to_canonical, m.levels, two_d);
    const auto canonical = Apply(to_canonical, shapes[k].points);
    for (int level = 0; level < m.levels; ++level) {
      const double f = std::ldexp(1.0, -level);
      CanonicalShape scaled{};
      for (int i = 0; i < kLandmarkCount; ++i)
        scaled[std::size_t(i)] = f * canonical[std::size_t(i)];
      for (int i = 0; i < kLandmarkCount; ++i) {
        const Point2 p = scaled[std::size_t(i)];
        if (two_d) {
          Descriptor2D(pyramid, level, int(std::lround(p.x)), int(std::lround(p.y)), m.profile_half,
                       descriptor);
        } else {
          const std::vector<float> line = NormalDerivative(pyramid.grey[std::size_t(level)], p,
                                                           NormalAt(scaled, i), m.profile_half);
          for (int j = 0; j < size; ++j) descriptor[j] = line[std::size_t(j)];
          Normalise(descriptor);
        }
        const Eigen::VectorXd d = descriptor.cast<double>();
        moments[std::size_t(level) * kLandmarkCount + std::size_t(i)].Add(d);
      }
    }
  }
  for (ProfileMoments& pm : moments) pm.Flush();
  return moments;
}

// A landmark's profile model from the moments of its n descriptors: the full inverse covariance
// (1D) or the leading eigenvectors plus an isotropic rest (2D).
ProfileModel ProfileFromMoments(const ProfileMoments& moments, double n, bool two_d,
                                int eigen_rank) {
  const Eigen::Index size = moments.sum.size();
  const Eigen::VectorXd mu = moments.sum / n;
  Eigen::MatrixXd cov = moments.outer.selfadjointView<Eigen::Lower>();
  cov = cov / n - mu * mu.transpose();
  // A little ridge keeps the rarely varying directions from dominating the distance.
  cov.diagonal().array() += 1e-3 * cov.trace() / double(size);
  ProfileModel pm;
  pm.mean = mu.cast<float>();
  if (!two_d) {
    pm.inverse_covariance = cov.inverse().cast<float>();
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e(cov);
    const int rank = std::min(eigen_rank, int(size) - 1);
    const Eigen::VectorXd ev = e.eigenvalues().reverse();
    pm.eigenvalues = ev.head(rank).cast<float>();
    pm.eigenvectors = e.eigenvectors().rowwise().reverse().leftCols(rank).transpose().cast<float>();
    pm.rest_variance = float(std::max(ev.tail(size - rank).mean(), 1e-12));
  }
  return pm;
}

}  // namespace

AsmModel TrainAsm(const std::vector<Shape68>& shapes, const std::function<Image(int)>& load,
                  const AsmTrainingOptions& options) {
  if (shapes.size() < 10)
    throw std::invalid_argument("an ASM needs at least 10 annotated images, got " +
                                std::to_string(shapes.size()));
  if (options.levels < 1 || options.levels > 5)
    throw std::invalid_argument("ASM levels must be 1..5");
  AsmModel m;
  m.profile = options.profile;
  m.levels = options.levels;
  m.profile_half = options.profile == ProfileKind::k1D ? 6 : 3;
  m.search_half = options.profile == ProfileKind::k1D ? 4 : 3;
  m.training_shapes = static_cast<int>(shapes.size());

  std::vector<Eigen::VectorXd> aligned;
  const CanonicalShape mean = GeneralisedProcrustes(shapes, aligned);
  m.mean = Vector(mean);
  FitShapeModes(aligned, options, m);
  m.box_mean = BoxMean(shapes, options);

  const std::vector<ProfileMoments> moments = ProfileMomentsOf(shapes, load, mean, m);
  const double n = double(shapes.size());
  const bool two_d = m.profile == ProfileKind::k2D;
  m.profiles.assign(std::size_t(m.levels), std::vector<ProfileModel>(kLandmarkCount));
  for (int level = 0; level < m.levels; ++level)
    for (int i = 0; i < kLandmarkCount; ++i)
      m.profiles[std::size_t(level)][std::size_t(i)] =
          ProfileFromMoments(moments[std::size_t(level) * kLandmarkCount + std::size_t(i)], n,
                             two_d, options.eigen_rank);
  return m;
}

// ---------------------------------------------------------------------------------------------
// File format: little-endian binary.

namespace {

constexpr char kMagic[8] = {'A', 'V', 'P', 'A', 'S', 'M', '\n', 0};

class Writer {
 public:
  template <typename T>
  void Put(const T& value) {
    text_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void PutFloats(const float* data, std::size_t n) {
    text_.append(reinterpret_cast<const char*>(data), n * sizeof(float));
  }
  void PutDoubles(const double* data, std::size_t n) {
    text_.append(reinterpret_cast<const char*>(data), n * sizeof(double));
  }
  void Matrix(const Eigen::MatrixXf& m) {
    Put(std::int32_t(m.rows())), Put(std::int32_t(m.cols()));
    const Eigen::MatrixXf c = m;  // column-major, contiguous
    PutFloats(c.data(), std::size_t(c.size()));
  }
  std::string& text() { return text_; }

 private:
  std::string text_;
};

class Reader {
 public:
  Reader(std::string text, std::string source)
      : text_(std::move(text)), source_(std::move(source)) {}
  template <typename T>
  T Get() {
    T value;
    Take(&value, sizeof(T));
    return value;
  }
  void Take(void* out, std::size_t n) {
    if (n == 0) return;  // an empty array's data() may be null, which memcpy must not get
    if (pos_ + n > text_.size()) throw std::runtime_error(source_ + ": truncated ASM model file");
    std::memcpy(out, text_.data() + pos_, n);
    pos_ += n;
  }
  int Count(int limit, const char* what) {
    const auto v = Get<std::int32_t>();
    if (v < 0 || v > limit)
      throw std::runtime_error(source_ + ": corrupt ASM model (" + what + " " + std::to_string(v) +
                               ")");
    return v;
  }
  Eigen::MatrixXf Matrix() {
    const int rows = Count(4096, "rows"), cols = Count(4096, "columns");
    // The file must hold the values before anything is allocated for them.
    if (std::size_t(rows) * std::size_t(cols) * sizeof(float) > text_.size() - pos_)
      throw std::runtime_error(source_ + ": truncated ASM model file");
    Eigen::MatrixXf m(rows, cols);
    Take(m.data(), std::size_t(m.size()) * sizeof(float));
    return m;
  }
  // A matrix that must be one column (Eigen assigns another shape to a vector without a check
  // in a release build).
  Eigen::VectorXf Vector(const char* what) {
    Eigen::MatrixXf m = Matrix();
    if (m.cols() != 1)
      throw std::runtime_error(source_ + ": corrupt ASM model (" + what + " is not a column)");
    return m.col(0);
  }
  bool AtEnd() const { return pos_ == text_.size(); }

 private:
  std::string text_;
  std::string source_;
  std::size_t pos_ = 0;
};

}  // namespace

void SaveAsmModel(const std::filesystem::path& path, const AsmModel& m) {
  Writer w;
  w.text().append(kMagic, sizeof kMagic);
  w.Put(std::int32_t(AsmModel::kFormatVersion));
  w.Put(std::int32_t(m.profile == ProfileKind::k1D ? 1 : 2));
  w.Put(std::int32_t(m.levels)), w.Put(std::int32_t(m.profile_half)),
      w.Put(std::int32_t(m.search_half));
  w.Put(m.bound), w.Put(std::int32_t(m.max_iterations)), w.Put(std::int32_t(m.training_shapes));
  w.Put(std::int32_t(m.modes.cols()));
  w.PutDoubles(m.mean.data(), std::size_t(m.mean.size()));
  w.PutDoubles(m.modes.data(), std::size_t(m.modes.size()));
  w.PutDoubles(m.variances.data(), std::size_t(m.variances.size()));
  for (const Point2& p : m.box_mean) w.Put(p.x), w.Put(p.y);
  for (const auto& level : m.profiles)
    for (const ProfileModel& pm : level) {
      w.Matrix(pm.mean);
      w.Matrix(pm.inverse_covariance);
      w.Matrix(pm.eigenvectors);
      w.Matrix(pm.eigenvalues);
      w.Put(pm.rest_variance);
    }
  WriteFileAtomically(path, w.text());
}

AsmModel LoadAsmModel(const std::filesystem::path& path) {
  return WithFileErrors(path, [&] {
    const std::string source = path.string();
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(source + ": cannot open");
    std::ostringstream text;
    text << in.rdbuf();
    Reader r(text.str(), source);
    char magic[sizeof kMagic];
    try {
      r.Take(magic, sizeof magic);
    } catch (const std::runtime_error&) {
      throw std::runtime_error(source + ": not an avpuppet ASM model");
    }
    if (std::memcmp(magic, kMagic, sizeof kMagic) != 0)
      throw std::runtime_error(source + ": not an avpuppet ASM model");
    const int version = r.Get<std::int32_t>();
    if (version < 1 || version > AsmModel::kFormatVersion)
      throw std::runtime_error(
          source + ": ASM model version " + std::to_string(version) +
          " is not supported (newest: " + std::to_string(AsmModel::kFormatVersion) + ")");
    AsmModel m;
    const int kind = r.Get<std::int32_t>();
    if (kind != 1 && kind != 2)
      throw std::runtime_error(source + ": corrupt ASM model (profile kind)");
    m.profile = kind == 1 ? ProfileKind::k1D : ProfileKind::k2D;
    m.levels = r.Count(5, "levels");
    m.profile_half = r.Count(20, "profile size");
    m.search_half = r.Count(20, "search range");
    m.bound = r.Get<double>();
    m.max_iterations = r.Count(100, "iterations");
    m.training_shapes = r.Count(1 << 28, "shapes");
    const int modes = r.Count(2 * kLandmarkCount, "modes");
    m.mean.resize(2 * kLandmarkCount);
    r.Take(m.mean.data(), sizeof(double) * 2 * kLandmarkCount);
    m.modes.resize(2 * kLandmarkCount, modes);
    r.Take(m.modes.data(), sizeof(double) * std::size_t(m.modes.size()));
    m.variances.resize(modes);
    r.Take(m.variances.data(), sizeof(double) * std::size_t(modes));
    for (Point2& p : m.box_mean) p.x = r.Get<double>(), p.y = r.Get<double>();
    const int size = m.ProfileSize();
    m.profiles.assign(std::size_t(m.levels), std::vector<ProfileModel>(kLandmarkCount));
    for (auto& level : m.profiles)
      for (ProfileModel& pm : level) {
        pm.mean = r.Vector("profile mean");
        pm.inverse_covariance = r.Matrix();
        pm.eigenvectors = r.Matrix();
        pm.eigenvalues = r.Vector("eigenvalues");
        pm.rest_variance = r.Get<float>();
        const bool ok =
            pm.mean.size() == size &&
            (m.profile == ProfileKind::k1D
                 ? pm.inverse_covariance.rows() == size && pm.inverse_covariance.cols() == size
                 : pm.eigenvectors.cols() == size &&
                       pm.eigenvalues.size() == pm.eigenvectors.rows());
        if (!ok) throw std::runtime_error(source + ": corrupt ASM model (profile sizes)");
      }
    if (!r.AtEnd()) throw std::runtime_error(source + ": corrupt ASM model (trailing bytes)");
    return m;
  });
}

}  // namespace avp::landmarks
