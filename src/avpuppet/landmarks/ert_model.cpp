#include "avpuppet/landmarks/ert_model.h"

#include <dlib/image_processing/shape_predictor.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "avpuppet/core/geometry.h"

namespace avp::landmarks {

struct ErtModel::Cascade {
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;
};

ErtModel::ErtModel() : cascade_(std::make_unique<Cascade>()) {}
ErtModel::ErtModel(ErtModel&&) noexcept = default;
ErtModel& ErtModel::operator=(ErtModel&&) noexcept = default;
ErtModel::~ErtModel() = default;

ErtModel ErtModel::Load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open landmark model: " + path.string());
  ErtModel model;
  Cascade& c = *model.cascade_;
  try {
    // The field order of dlib::serialize(const shape_predictor&), version 1.
    int version = 0;
    dlib::deserialize(version, in);
    if (version != 1) throw dlib::serialization_error("unexpected shape_predictor version");
    dlib::deserialize(c.initial_shape, in);
    dlib::deserialize(c.forests, in);
    dlib::deserialize(c.anchor_idx, in);
    dlib::deserialize(c.deltas, in);
  } catch (const dlib::serialization_error& e) {
    throw std::runtime_error("not a dlib shape predictor model: " + path.string());
  }
  if (c.initial_shape.size() != 2 * kLandmarkCount)
    throw std::runtime_error("landmark model " + path.string() + " has " +
                             std::to_string(c.initial_shape.size() / 2) + " points, expected 68");
  if (c.forests.size() != c.anchor_idx.size() || c.forests.size() != c.deltas.size())
    throw std::runtime_error("corrupt landmark model: " + path.string());
  for (int i = 0; i < kLandmarkCount; ++i)
    model.mean_shape_[static_cast<std::size_t>(i)] = {c.initial_shape(2 * i),
                                                      c.initial_shape(2 * i + 1)};
  return model;
}

namespace {

struct UnitToImage {
  double left, top, sx, sy;
  Point2 operator()(double u, double v) const { return {left + u * sx, top + v * sy}; }
};

UnitToImage MakeUnitToImage(const Box& box) {
  return {box.left, box.top, box.width - 1.0, box.height - 1.0};
}

// Mean of B, G, R as dlib's get_pixel_intensity(bgr_pixel) computes it, so features match the
// values the model was trained on.
inline float Intensity(const Image& image, long x, long y) {
  const std::uint8_t* p = image.row(static_cast<int>(y)) + x * image.channels();
  if (image.channels() == 1) return p[0];
  return static_cast<float>((static_cast<unsigned>(p[0]) + p[1] + p[2]) / 3);
}

}  // namespace

Shape68 ErtModel::Predict(const Image& image, const Box& box) const {
  const Cascade& c = *cascade_;
  const UnitToImage to_image = MakeUnitToImage(box);
  dlib::matrix<float, 0, 1> shape = c.initial_shape;
  std::vector<float> features;
  for (std::size_t level = 0; level < c.forests.size(); ++level) {
    const std::vector<unsigned long>& anchors = c.anchor_idx[level];
    const std::vector<dlib::vector<float, 2>>& deltas = c.deltas[level];
    const dlib::matrix<float, 2, 2> tform = dlib::matrix_cast<float>(
        dlib::impl::find_tform_between_shapes(c.initial_shape, shape).get_m());
    features.resize(deltas.size());
    for (std::size_t i = 0; i < deltas.size(); ++i) {
      const dlib::vector<float, 2> unit =
          tform * deltas[i] + dlib::impl::location(shape, anchors[i]);
      const Point2 p = to_image(unit.x(), unit.y());
      // dlib rounds the sample position to the nearest pixel (dlib::point conversion).
      const long x = std::lround(p.x), y = std::lround(p.y);
      features[i] = (x >= 0 && y >= 0 && x < image.width() && y < image.height())
                        ? Intensity(image, x, y)
                        : 0.0f;
    }
    unsigned long leaf = 0;
    for (const dlib::impl::regression_tree& tree : c.forests[level]) shape += tree(features, leaf);
  }
  Shape68 out;
  for (int i = 0; i < kLandmarkCount; ++i) out[i] = to_image(shape(2 * i), shape(2 * i + 1));
  return out;
}

Box ErtModel::BoxFromShape(const Shape68& shape) const {
  // The unit box maps to (left, top) + (u, v) * (side - 1); fit that scale and offset.
  const ScaleTranslation fit = FitScaleTranslation(mean_shape_, shape.points);
  return {fit.translation.x, fit.translation.y, fit.scale + 1.0, fit.scale + 1.0};
}

}  // namespace avp::landmarks
