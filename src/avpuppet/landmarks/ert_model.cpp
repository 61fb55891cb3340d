#include "avpuppet/landmarks/ert_model.h"

#include <dlib/image_processing/shape_predictor.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <stdexcept>

#include "avpuppet/core/geometry.h"

namespace avp::landmarks {

// The cascade in flat arrays. dlib keeps every leaf as its own heap-allocated matrix; a frame
// visits one leaf in each of the 7500 trees, and chasing those pointers through the model's
// 65 MB of leaves dominated the run time. Here a level's leaves are one contiguous block, all
// of a level's leaf indices are found first (they depend only on that level's features), and
// the leaves are then summed with the next ones prefetched.
namespace {
struct CascadeLevel {
  std::vector<std::uint32_t> anchor;          // landmark each feature pixel hangs off
  std::vector<dlib::vector<float, 2>> delta;  // its offset from that landmark, unit box
  int trees = 0;
  int splits_per_tree = 0;                // complete binary trees: leaves = splits + 1
  std::vector<std::uint32_t> idx1, idx2;  // [tree * splits_per_tree + node]
  std::vector<float> thresh;
  std::vector<float> leaves;  // [(tree * (splits_per_tree + 1) + leaf) * shape_size]
};
}  // namespace

struct ErtModel::Cascade {
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<CascadeLevel> levels;
};

namespace {

CascadeLevel FlattenLevel(const std::vector<dlib::impl::regression_tree>& forest,
                          const std::vector<unsigned long>& anchors,
                          const std::vector<dlib::vector<float, 2>>& deltas, long shape_size,
                          const std::string& name) {
  CascadeLevel level;
  level.anchor.assign(anchors.begin(), anchors.end());
  level.delta = deltas;
  level.trees = static_cast<int>(forest.size());
  if (forest.empty()) return level;
  level.splits_per_tree = static_cast<int>(forest.front().splits.size());
  const std::size_t leaves = static_cast<std::size_t>(level.splits_per_tree) + 1;
  level.leaves.reserve(forest.size() * leaves * static_cast<std::size_t>(shape_size));
  for (const dlib::impl::regression_tree& tree : forest) {
    if (tree.splits.size() + 1 != leaves || tree.leaf_values.size() != leaves)
      throw std::runtime_error("unsupported landmark model (irregular trees): " + name);
    for (const dlib::impl::split_feature& split : tree.splits) {
      if (split.idx1 >= deltas.size() || split.idx2 >= deltas.size())
        throw std::runtime_error("corrupt landmark model: " + name);
      level.idx1.push_back(static_cast<std::uint32_t>(split.idx1));
      level.idx2.push_back(static_cast<std::uint32_t>(split.idx2));
      level.thresh.push_back(split.thresh);
    }
    for (const dlib::matrix<float, 0, 1>& leaf : tree.leaf_values) {
      if (leaf.size() != shape_size) throw std::runtime_error("corrupt landmark model: " + name);
      level.leaves.insert(level.leaves.end(), leaf.begin(), leaf.end());
    }
  }
  return level;
}

}  // namespace

ErtModel::ErtModel() : cascade_(std::make_unique<Cascade>()) {}
ErtModel::ErtModel(ErtModel&&) noexcept = default;
ErtModel& ErtModel::operator=(ErtModel&&) noexcept = default;
ErtModel::~ErtModel() = default;

ErtModel ErtModel::Load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open landmark model: " + path.string());
  ErtModel model;
  Cascade& c = *model.cascade_;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;
  try {
    // The field order of dlib::serialize(const shape_predictor&), version 1.
    int version = 0;
    dlib::deserialize(version, in);
    if (version != 1) throw dlib::serialization_error("unexpected shape_predictor version");
    dlib::deserialize(c.initial_shape, in);
    dlib::deserialize(forests, in);
    dlib::deserialize(anchor_idx, in);
    dlib::deserialize(deltas, in);
  } catch (const dlib::serialization_error& e) {
    throw std::runtime_error("not a dlib shape predictor model: " + path.string());
  }
  if (c.initial_shape.size() != 2 * kLandmarkCount)
    throw std::runtime_error("landmark model " + path.string() + " has " +
                             std::to_string(c.initial_shape.size() / 2) + " points, expected 68");
  if (forests.size() != anchor_idx.size() || forests.size() != deltas.size())
    throw std::runtime_error("corrupt landmark model: " + path.string());
  for (std::size_t i = 0; i < forests.size(); ++i) {
    if (anchor_idx[i].size() != deltas[i].size())
      throw std::runtime_error("corrupt landmark model: " + path.string());
    for (unsigned long a : anchor_idx[i])
      if (a >= static_cast<unsigned long>(kLandmarkCount))
        throw std::runtime_error("corrupt landmark model: " + path.string());
    c.levels.push_back(
        FlattenLevel(forests[i], anchor_idx[i], deltas[i], c.initial_shape.size(), path.string()));
    forests[i] = {};  // free dlib's copy level by level: the model is ~100 MB
  }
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
  constexpr int kSize = 2 * kLandmarkCount;
  dlib::matrix<float, 0, 1> shape = c.initial_shape;
  std::vector<float> features;
  std::vector<std::uint32_t> leaf_of_tree;
  for (const CascadeLevel& level : c.levels) {
    const dlib::matrix<float, 2, 2> tform = dlib::matrix_cast<float>(
        dlib::impl::find_tform_between_shapes(c.initial_shape, shape).get_m());
    features.resize(level.delta.size());
    for (std::size_t i = 0; i < level.delta.size(); ++i) {
      const dlib::vector<float, 2> unit =
          tform * level.delta[i] + dlib::impl::location(shape, level.anchor[i]);
      const Point2 p = to_image(unit.x(), unit.y());
      // dlib rounds the sample position to the nearest pixel (dlib::point conversion).
      const long x = std::lround(p.x), y = std::lround(p.y);
      features[i] = (x >= 0 && y >= 0 && x < image.width() && y < image.height())
                        ? Intensity(image, x, y)
                        : 0.0f;
    }

    const std::size_t splits = static_cast<std::size_t>(level.splits_per_tree);
    leaf_of_tree.resize(static_cast<std::size_t>(level.trees));
    for (std::size_t t = 0; t < leaf_of_tree.size(); ++t) {
      const std::size_t base = t * splits;
      std::size_t node = 0;
      while (node < splits) {
        const std::size_t k = base + node;
        node = features[level.idx1[k]] - features[level.idx2[k]] > level.thresh[k] ? 2 * node + 1
                                                                                   : 2 * node + 2;
      }
      leaf_of_tree[t] = static_cast<std::uint32_t>(t * (splits + 1) + (node - splits));
    }

    // Added tree by tree in dlib's order: a different float summation order moves later
    // feature pixels across rounding boundaries and the cascade then takes other leaves.
    float* current = &shape(0);
    constexpr std::size_t kAhead = 4;
    for (std::size_t t = 0; t < leaf_of_tree.size(); ++t) {
      if (t + kAhead < leaf_of_tree.size()) {
        const float* next = level.leaves.data() + std::size_t{leaf_of_tree[t + kAhead]} * kSize;
        for (int line = 0; line < kSize; line += 16) __builtin_prefetch(next + line);
      }
      const float* leaf = level.leaves.data() + std::size_t{leaf_of_tree[t]} * kSize;
      for (int k = 0; k < kSize; ++k) current[k] += leaf[k];
    }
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
