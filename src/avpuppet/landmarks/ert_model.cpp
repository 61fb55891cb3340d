#include "avpuppet/landmarks/ert_model.h"

#include <dlib/image_processing/shape_predictor.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "avpuppet/core/cache_dir.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/core/json_fields.h"

namespace avp::landmarks {

// The cascade in flat arrays. dlib keeps every leaf as its own heap-allocated matrix; a frame
// visits one leaf in each of the 7500 trees, and chasing those pointers through the model's
// 65 MB of leaves dominated the run time. Here a level's leaves are one contiguous block, all
// of a level's leaf indices are found first (they depend only on that level's features), and
// the leaves are then summed with the next ones prefetched.
//
// The flat arrays are also what the model is stored as in the user's cache folder: reading
// dlib's file (deserialising 7500 trees of heap matrices) took about a second at every start;
// the flat copy is memory-mapped and only checked, so a command starts in milliseconds.
namespace {

// Views into the flat image (a mapped cache file or a buffer built from dlib's file).
struct CascadeLevel {
  std::size_t features = 0;
  const std::uint32_t* anchor = nullptr;  // landmark each feature pixel hangs off
  const float* delta = nullptr;           // its offset (x, y) from that landmark, unit box
  int trees = 0;
  int splits_per_tree = 0;              // complete binary trees: leaves = splits + 1
  const std::uint32_t* idx1 = nullptr;  // [tree * splits_per_tree + node]
  const std::uint32_t* idx2 = nullptr;
  const float* thresh = nullptr;
  const float* leaves = nullptr;  // [(tree * (splits_per_tree + 1) + leaf) * shape_size]
};

// The flat image, version 1: a header, the initial shape, then per level a level header and
// its arrays, each array starting on a multiple of kAlign bytes. Native byte order: the cache
// is written and read on one machine (the header's byte-order mark tells another apart).
constexpr char kFlatMagic[8] = {'A', 'V', 'P', 'E', 'R', 'T', '\n', '\0'};
constexpr std::uint32_t kFlatVersion = 1;
constexpr std::uint32_t kByteOrderMark = 0x01020304;
constexpr std::size_t kAlign = 64;

struct FlatHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t byte_order;
  std::uint64_t source_size;     // the dlib file's size in bytes ...
  std::int64_t source_mtime_ns;  // ... and modification time: a changed file is rebuilt
  std::uint64_t total_size;      // of the whole image
  std::uint32_t shape_size;      // 2 * 68
  std::uint32_t levels;
};

struct FlatLevelHeader {
  std::uint32_t features;
  std::uint32_t trees;
  std::uint32_t splits_per_tree;
  std::uint32_t reserved;
};

constexpr std::size_t Padded(std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

struct SourceStamp {
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
};

// Appends arrays to the flat image at aligned offsets.
class FlatWriter {
 public:
  template <typename T>
  void Append(const T* data, std::size_t count) {
    const std::size_t at = bytes_.size();
    bytes_.resize(at + Padded(count * sizeof(T)));
    if (count > 0) std::memcpy(bytes_.data() + at, data, count * sizeof(T));
  }
  template <typename T>
  void Append(const T& value) {
    Append(&value, 1);
  }
  std::vector<std::byte>& bytes() { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

// Reads aligned arrays back, refusing to step past the end.
class FlatReader {
 public:
  FlatReader(const std::byte* data, std::size_t size) : data_(data), size_(size) {}

  template <typename T>
  const T* Take(std::size_t count) {
    const std::size_t bytes = count * sizeof(T);
    if (count > (size_ - at_) / sizeof(T)) throw std::runtime_error("truncated");
    const T* out = reinterpret_cast<const T*>(data_ + at_);
    at_ += std::min(Padded(bytes), size_ - at_);
    return out;
  }
  bool AtEnd() const { return at_ == size_; }

 private:
  const std::byte* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

}  // namespace

struct ErtModel::Cascade {
  Cascade() = default;
  Cascade(const Cascade&) = delete;
  Cascade& operator=(const Cascade&) = delete;
  ~Cascade() {
    if (mapping) munmap(mapping, mapping_size);
  }

  // Points the levels into the flat image at `data` (which must outlive them). Throws
  // std::runtime_error when the image is not one for `stamp` or is inconsistent: an index out of
  // range would read out of bounds, so every index is checked once here.
  void Parse(const std::byte* data, std::size_t size, const SourceStamp& stamp);
  // Maps the cache file at `path` read-only and parses it; false (and nothing mapped) if it is
  // absent, stale or damaged.
  bool Map(const std::filesystem::path& path, const SourceStamp& stamp);

  // What the levels point into: a read-only mapping of the cache file, or `owned`.
  void* mapping = nullptr;
  std::size_t mapping_size = 0;
  std::vector<std::byte> owned;

  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<CascadeLevel> levels;
};

void ErtModel::Cascade::Parse(const std::byte* data, std::size_t size, const SourceStamp& stamp) {
  FlatReader in(data, size);
  const FlatHeader& h = *in.Take<FlatHeader>(1);
  if (std::memcmp(h.magic, kFlatMagic, sizeof kFlatMagic) != 0 || h.version != kFlatVersion ||
      h.byte_order != kByteOrderMark)
    throw std::runtime_error("not a flat model of this version");
  if (h.source_size != stamp.size || h.source_mtime_ns != stamp.mtime_ns)
    throw std::runtime_error("made from another version of the model file");
  if (h.total_size != size || h.shape_size != 2 * kLandmarkCount)
    throw std::runtime_error("inconsistent sizes");
  const float* initial = in.Take<float>(h.shape_size);
  initial_shape.set_size(h.shape_size);
  std::copy(initial, initial + h.shape_size, initial_shape.begin());
  levels.clear();
  for (std::uint32_t l = 0; l < h.levels; ++l) {
    const FlatLevelHeader& lh = *in.Take<FlatLevelHeader>(1);
    CascadeLevel& level = levels.emplace_back();
    level.features = lh.features;
    level.trees = static_cast<int>(lh.trees);
    level.splits_per_tree = static_cast<int>(lh.splits_per_tree);
    const std::size_t nodes = std::size_t{lh.trees} * lh.splits_per_tree;
    level.anchor = in.Take<std::uint32_t>(lh.features);
    level.delta = in.Take<float>(2 * std::size_t{lh.features});
    level.idx1 = in.Take<std::uint32_t>(nodes);
    level.idx2 = in.Take<std::uint32_t>(nodes);
    level.thresh = in.Take<float>(nodes);
    level.leaves = in.Take<float>(std::size_t{lh.trees} * (lh.splits_per_tree + 1) * h.shape_size);
    for (std::size_t i = 0; i < lh.features; ++i)
      if (level.anchor[i] >= static_cast<std::uint32_t>(kLandmarkCount))
        throw std::runtime_error("anchor out of range");
    for (std::size_t k = 0; k < nodes; ++k)
      if (level.idx1[k] >= lh.features || level.idx2[k] >= lh.features)
        throw std::runtime_error("feature index out of range");
  }
  if (!in.AtEnd()) throw std::runtime_error("trailing bytes");
}

bool ErtModel::Cascade::Map(const std::filesystem::path& path, const SourceStamp& stamp) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  void* view = MAP_FAILED;
  if (::fstat(fd, &st) == 0 && st.st_size > 0)
    view = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (view == MAP_FAILED) return false;
  mapping = view;
  mapping_size = static_cast<std::size_t>(st.st_size);
  try {
    Parse(static_cast<const std::byte*>(mapping), mapping_size, stamp);
    return true;
  } catch (const std::runtime_error&) {
    ::munmap(mapping, mapping_size);
    mapping = nullptr;
    levels.clear();
    return false;
  }
}

namespace {

void AppendLevel(FlatWriter& out, const std::vector<dlib::impl::regression_tree>& forest,
                 const std::vector<unsigned long>& anchors,
                 const std::vector<dlib::vector<float, 2>>& deltas, long shape_size,
                 const std::string& name) {
  if (anchors.size() != deltas.size()) throw std::runtime_error("corrupt landmark model: " + name);
  FlatLevelHeader header{};
  header.features = static_cast<std::uint32_t>(deltas.size());
  header.trees = static_cast<std::uint32_t>(forest.size());
  header.splits_per_tree =
      forest.empty() ? 0 : static_cast<std::uint32_t>(forest.front().splits.size());
  const std::size_t leaves = std::size_t{header.splits_per_tree} + 1;
  std::vector<std::uint32_t> anchor, idx1, idx2;
  std::vector<float> delta, thresh, leaf_values;
  for (unsigned long a : anchors) {
    if (a >= static_cast<unsigned long>(kLandmarkCount))
      throw std::runtime_error("corrupt landmark model: " + name);
    anchor.push_back(static_cast<std::uint32_t>(a));
  }
  for (const dlib::vector<float, 2>& d : deltas) delta.insert(delta.end(), {d.x(), d.y()});
  leaf_values.reserve(forest.size() * leaves * static_cast<std::size_t>(shape_size));
  for (const dlib::impl::regression_tree& tree : forest) {
    if (tree.splits.size() + 1 != leaves || tree.leaf_values.size() != leaves)
      throw std::runtime_error("unsupported landmark model (irregular trees): " + name);
    for (const dlib::impl::split_feature& split : tree.splits) {
      if (split.idx1 >= deltas.size() || split.idx2 >= deltas.size())
        throw std::runtime_error("corrupt landmark model: " + name);
      idx1.push_back(static_cast<std::uint32_t>(split.idx1));
      idx2.push_back(static_cast<std::uint32_t>(split.idx2));
      thresh.push_back(split.thresh);
    }
    for (const dlib::matrix<float, 0, 1>& leaf : tree.leaf_values) {
      if (leaf.size() != shape_size) throw std::runtime_error("corrupt landmark model: " + name);
      leaf_values.insert(leaf_values.end(), leaf.begin(), leaf.end());
    }
  }
  out.Append(header);
  out.Append(anchor.data(), anchor.size());
  out.Append(delta.data(), delta.size());
  out.Append(idx1.data(), idx1.size());
  out.Append(idx2.data(), idx2.size());
  out.Append(thresh.data(), thresh.size());
  out.Append(leaf_values.data(), leaf_values.size());
}

// dlib's shape_predictor file (the field order of dlib::serialize(const shape_predictor&),
// version 1) as a flat image.
std::vector<std::byte> FlattenDlibModel(const std::filesystem::path& path,
                                        const SourceStamp& stamp) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open landmark model: " + path.string());
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;
  try {
    int version = 0;
    dlib::deserialize(version, in);
    if (version != 1) throw dlib::serialization_error("unexpected shape_predictor version");
    dlib::deserialize(initial_shape, in);
    dlib::deserialize(forests, in);
    dlib::deserialize(anchor_idx, in);
    dlib::deserialize(deltas, in);
  } catch (const dlib::serialization_error& e) {
    throw std::runtime_error("not a dlib shape predictor model: " + path.string());
  }
  if (initial_shape.size() != 2 * kLandmarkCount)
    throw std::runtime_error("landmark model " + path.string() + " has " +
                             std::to_string(initial_shape.size() / 2) + " points, expected 68");
  if (forests.size() != anchor_idx.size() || forests.size() != deltas.size())
    throw std::runtime_error("corrupt landmark model: " + path.string());

  FlatWriter out;
  FlatHeader header{};
  std::memcpy(header.magic, kFlatMagic, sizeof kFlatMagic);
  header.version = kFlatVersion;
  header.byte_order = kByteOrderMark;
  header.source_size = stamp.size;
  header.source_mtime_ns = stamp.mtime_ns;
  header.shape_size = static_cast<std::uint32_t>(initial_shape.size());
  header.levels = static_cast<std::uint32_t>(forests.size());
  out.Append(header);
  out.Append(&initial_shape(0), static_cast<std::size_t>(initial_shape.size()));
  for (std::size_t i = 0; i < forests.size(); ++i) {
    AppendLevel(out, forests[i], anchor_idx[i], deltas[i], initial_shape.size(), path.string());
    forests[i] = {};  // free dlib's copy level by level: the model is ~100 MB
  }
  const std::uint64_t total = out.bytes().size();
  std::memcpy(out.bytes().data() + offsetof(FlatHeader, total_size), &total, sizeof total);
  return std::move(out.bytes());
}

SourceStamp StampOf(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    throw std::runtime_error("cannot open landmark model: " + path.string());
  return {static_cast<std::uint64_t>(st.st_size),
          static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec};
}

// <cache>/ert-<stem>-<digest of the absolute path>.flat: one cache file per model file.
std::optional<std::filesystem::path> FlatCachePath(const std::filesystem::path& source) {
  const std::optional<std::filesystem::path> dir = UserCacheDir();
  if (!dir) return std::nullopt;
  return *dir /
         ("ert-" + source.stem().string() + "-" +
          json_fields::Digest(std::filesystem::absolute(source).lexically_normal().string()) +
          ".flat");
}

}  // namespace

ErtModel::ErtModel() : cascade_(std::make_unique<Cascade>()) {}
ErtModel::ErtModel(ErtModel&&) noexcept = default;
ErtModel& ErtModel::operator=(ErtModel&&) noexcept = default;
ErtModel::~ErtModel() = default;

ErtModel ErtModel::Load(const std::filesystem::path& path) {
  const SourceStamp stamp = StampOf(path);
  ErtModel model;
  Cascade& c = *model.cascade_;
  const std::optional<std::filesystem::path> cache = FlatCachePath(path);
  if (!cache || !c.Map(*cache, stamp)) {
    c.owned = FlattenDlibModel(path, stamp);
    c.Parse(c.owned.data(), c.owned.size(), stamp);
    if (cache)
      WriteCacheFile(
          *cache, std::string_view(reinterpret_cast<const char*>(c.owned.data()), c.owned.size()));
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
    features.resize(level.features);
    for (std::size_t i = 0; i < level.features; ++i) {
      const dlib::vector<float, 2> delta(level.delta[2 * i], level.delta[2 * i + 1]);
      const dlib::vector<float, 2> unit =
          tform * delta + dlib::impl::location(shape, level.anchor[i]);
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
        const float* next = level.leaves + std::size_t{leaf_of_tree[t + kAhead]} * kSize;
        for (int line = 0; line < kSize; line += 16) __builtin_prefetch(next + line);
      }
      const float* leaf = level.leaves + std::size_t{leaf_of_tree[t]} * kSize;
      for (int k = 0; k < kSize; ++k) current[k] += leaf[k];
    }
  }
  Shape68 out;
  for (int i = 0; i < kLandmarkCount; ++i) out[i] = to_image(shape(2 * i), shape(2 * i + 1));
  return out;
}

bool ErtModel::from_cache() const { return cascade_->mapping != nullptr; }

Box ErtModel::BoxFromShape(const Shape68& shape) const {
  // The unit box maps to (left, top) + (u, v) * (side - 1); fit that scale and offset.
  const ScaleTranslation fit = FitScaleTranslation(mean_shape_, shape.points);
  return {fit.translation.x, fit.translation.y, fit.scale + 1.0, fit.scale + 1.0};
}

}  // namespace avp::landmarks
