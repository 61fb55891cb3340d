// Loading the landmark model (dlib's file, installed by scripts/setup; no ../shared/data): files
// that are not models, the mean shape's box, and the flat, memory-mapped copy in the user's cache
// folder - written on the first load, used on the next, rebuilt when stale or damaged, skipped
// when unwritable - with the same landmarks whichever way the model was loaded. The cache's
// failure cases use a small model that dlib's own trainer writes (the same file format as the
// 100 MB default model, which would take most of this test's time to read under the
// sanitizers).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include <dlib/image_processing/shape_predictor_trainer.h>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/landmarks/ert_model.h"
#include "avpuppet/landmarks/landmark_tracker.h"

namespace avp::landmarks {
namespace {

namespace fs = std::filesystem;

class ErtCacheTest : public ::testing::Test {
 protected:
  void SetUp() override { ::setenv("AVP_CACHE_DIR", (dir_ / "cache").c_str(), 1); }
  void TearDown() override { ::unsetenv("AVP_CACHE_DIR"); }

  std::vector<fs::path> CacheFiles() const {
    std::vector<fs::path> out;
    if (fs::is_directory(dir_ / "cache"))
      for (const auto& e : fs::directory_iterator(dir_ / "cache")) out.push_back(e.path());
    return out;
  }

  avp::testing::TempDir temp_;
  const fs::path dir_ = temp_.path();
};

// A textured grey image: the cascade's pixel-difference features then take varied branches.
Image Texture() {
  Image image(240, 240, 1);
  std::mt19937 random(7);
  std::uniform_int_distribution<int> noise(0, 40);
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x)
      image.row(y)[x] = static_cast<std::uint8_t>(
          100 + 60 * std::sin(x * 0.11) * std::cos(y * 0.07) + noise(random));
  return image;
}

void ExpectSamePrediction(const ErtModel& a, const ErtModel& b) {
  const Image image = Texture();
  for (const Box& box : {Box{30, 40, 150, 150}, Box{60.5, 52.25, 121, 121}}) {
    const Shape68 pa = a.Predict(image, box), pb = b.Predict(image, box);
    for (int i = 0; i < kLandmarkCount; ++i) {
      EXPECT_EQ(pa[i].x, pb[i].x) << "landmark " << i;
      EXPECT_EQ(pa[i].y, pb[i].y) << "landmark " << i;
    }
  }
}

// A small 68-point model trained by dlib on textured images (a few trees of depth 2), written to
// `path` in dlib's format.
void WriteSmallModel(const fs::path& path) {
  std::mt19937 random(11);
  std::normal_distribution<double> jitter(0.0, 2.0);
  std::uniform_int_distribution<int> noise(0, 255);
  dlib::array<dlib::array2d<unsigned char>> images(6);
  std::vector<std::vector<dlib::full_object_detection>> faces(images.size());
  for (std::size_t k = 0; k < images.size(); ++k) {
    images[k].set_size(120, 120);
    for (long y = 0; y < 120; ++y)
      for (long x = 0; x < 120; ++x) images[k][y][x] = static_cast<unsigned char>(noise(random));
    std::vector<dlib::point> parts;
    for (int i = 0; i < kLandmarkCount; ++i)
      parts.emplace_back(long(30 + (i % 9) * 7 + jitter(random)),
                         long(30 + (i / 9) * 7 + jitter(random)));
    faces[k].emplace_back(dlib::rectangle(20, 20, 100, 100), parts);
  }
  dlib::shape_predictor_trainer trainer;
  trainer.set_cascade_depth(3);
  trainer.set_num_trees_per_cascade_level(4);
  trainer.set_tree_depth(2);
  trainer.set_oversampling_amount(2);
  trainer.set_feature_pool_size(40);
  trainer.set_num_test_splits(5);
  trainer.set_num_threads(1);
  const dlib::shape_predictor model = trainer.train(images, faces);
  dlib::serialize(path.string()) << model;
}

TEST_F(ErtCacheTest, FirstLoadWritesTheFlatCopyAndTheNextMapsIt) {
  const ErtModel first = ErtModel::Load(kDefaultErtModel);
  EXPECT_FALSE(first.from_cache());
  const auto files = CacheFiles();
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].extension(), ".flat");
  EXPECT_EQ(files[0].filename().string().rfind("ert-shape_predictor_68_face_landmarks-", 0), 0u);
  char magic[6] = {};
  std::ifstream(files[0], std::ios::binary).read(magic, sizeof magic);
  EXPECT_EQ(std::string(magic, sizeof magic), "AVPERT");

  const ErtModel second = ErtModel::Load(kDefaultErtModel);
  EXPECT_TRUE(second.from_cache());
  ExpectSamePrediction(first, second);
  for (int i = 0; i < kLandmarkCount; ++i)
    EXPECT_EQ(first.MeanShape()[i].x, second.MeanShape()[i].x);
}

TEST_F(ErtCacheTest, DamagedCacheIsRebuilt) {
  const fs::path model = dir_ / "small.dat";
  WriteSmallModel(model);
  const ErtModel reference = ErtModel::Load(model);
  const auto files = CacheFiles();
  ASSERT_EQ(files.size(), 1u);
  const auto size = fs::file_size(files[0]);
  fs::resize_file(files[0], size / 2);  // truncated, as by a full disk
  const ErtModel rebuilt = ErtModel::Load(model);
  EXPECT_FALSE(rebuilt.from_cache());
  EXPECT_EQ(fs::file_size(files[0]), size);
  ExpectSamePrediction(reference, rebuilt);

  {  // a wrong version number in an intact-sized file
    std::fstream f(files[0], std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(8);
    f.put('\x7f');
  }
  EXPECT_FALSE(ErtModel::Load(model).from_cache());
  EXPECT_TRUE(ErtModel::Load(model).from_cache());
}

TEST_F(ErtCacheTest, ChangedModelFileIsNotServedFromTheOldCopy) {
  // A copy of the model that then changes (same path, new modification time): the cached
  // flat image was made from the old file and must not be used.
  const fs::path model = dir_ / "model.dat";
  WriteSmallModel(model);
  const ErtModel first = ErtModel::Load(model);
  EXPECT_TRUE(ErtModel::Load(model).from_cache());
  fs::last_write_time(model, fs::last_write_time(model) + std::chrono::seconds(5));
  const ErtModel after = ErtModel::Load(model);
  EXPECT_FALSE(after.from_cache());
  EXPECT_TRUE(ErtModel::Load(model).from_cache());
  ExpectSamePrediction(first, after);

  // Not a model any more: the error of old, not the stale cache.
  { std::ofstream(model, std::ios::trunc) << "hello"; }
  EXPECT_THROW(ErtModel::Load(model), std::runtime_error);
}

TEST_F(ErtCacheTest, UnwritableCacheFolderStillLoads) {
  { std::ofstream(dir_ / "cache") << "a file where the folder should be"; }
  WriteSmallModel(dir_ / "small.dat");
  const ErtModel model = ErtModel::Load(dir_ / "small.dat");
  EXPECT_FALSE(model.from_cache());
  EXPECT_TRUE(fs::is_regular_file(dir_ / "cache"));
}

TEST(ErtModel, BoxFromShapeIsAFixedPointOfTheMeanShape) {
  const ErtModel model = ErtModel::Load(kDefaultErtModel);
  const Box box{40, 60, 151, 151};
  Shape68 placed;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const Point2 u = model.MeanShape()[static_cast<std::size_t>(i)];
    placed[i] = {box.left + u.x * (box.width - 1), box.top + u.y * (box.height - 1)};
  }
  const Box back = model.BoxFromShape(placed);
  EXPECT_NEAR(back.left, box.left, 1e-6);
  EXPECT_NEAR(back.top, box.top, 1e-6);
  EXPECT_NEAR(back.width, box.width, 1e-6);
}

TEST(ErtModel, RejectsFilesThatAreNotModels) {
  const fs::path bogus = fs::temp_directory_path() / "avp_not_a_model.dat";
  { std::ofstream(bogus) << "hello"; }
  EXPECT_THROW(ErtModel::Load(bogus), std::runtime_error);
  EXPECT_THROW(ErtModel::Load("/nonexistent/model.dat"), std::runtime_error);
  fs::remove(bogus);
  LandmarkTrackerOptions o;
  o.backend = "aam";
  EXPECT_THROW(LandmarkTracker::Create(o), std::invalid_argument);
  o.backend = "ert";
  o.model = "/nonexistent/model.dat";
  EXPECT_THROW(LandmarkTracker::Create(o), std::runtime_error);
}

}  // namespace
}  // namespace avp::landmarks
