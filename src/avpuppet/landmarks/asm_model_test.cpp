// The Active Shape Model backend on real annotations: training, the model file, and the search.
#include "avpuppet/landmarks/asm_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/pts.h"
#include "avpuppet/landmarks/ert_model.h"
#include "avpuppet/landmarks/landmark_tracker.h"
#include "avpuppet/video/image_io.h"

namespace avp::landmarks {
namespace {

namespace fs = std::filesystem;

struct Faces {
  std::vector<fs::path> images;
  std::vector<Shape68> shapes;
};

Faces Load(const fs::path& dir) {
  Faces f;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pts") {
      fs::path image = e.path();
      image.replace_extension(".jpg");
      if (!fs::exists(image)) image.replace_extension(".png");
      f.images.push_back(image);
      f.shapes.push_back(io::ReadPts(e.path()));
    }
  return f;
}

class Asm : public ::testing::TestWithParam<ProfileKind> {
 protected:
  void SetUp() override {
    const auto data = FindDataDir();
    if (!data || !fs::is_directory(*data / "faces300w/train/afw"))
      GTEST_SKIP()
          << "faces300w not found (set AVP_DATA_DIR or put ../shared/data beside the source)";
    faces_ = Load(*data / "faces300w/train/afw");
  }
  AsmModel Train() const {
    AsmTrainingOptions options;
    options.profile = GetParam();
    options.detector_box_mean = ErtModel::Load(kDefaultErtModel).MeanShape();
    return TrainAsm(
        faces_.shapes, [&](int i) { return video::LoadImage(faces_.images[std::size_t(i)]); },
        options);
  }
  Faces faces_;
};

TEST_P(Asm, ModelFileRoundTripsExactlyAndRejectsDamage) {
  const AsmModel model = Train();
  EXPECT_EQ(model.training_shapes, 337);
  EXPECT_GT(model.modes.cols(), 5);
  testing::TempDir dir;
  SaveAsmModel(dir.path() / "m.asm", model);
  const AsmModel back = LoadAsmModel(dir.path() / "m.asm");
  EXPECT_EQ(back.profile, model.profile);
  EXPECT_EQ(back.mean, model.mean);
  EXPECT_EQ(back.modes, model.modes);
  const int eye = landmark::kRightEyeOuterCorner, chin = landmark::kChin;
  EXPECT_EQ(back.profiles[2][eye].mean, model.profiles[2][eye].mean);
  EXPECT_EQ(back.profiles[0][chin].eigenvectors, model.profiles[0][chin].eigenvectors);
  const Shape68& truth = faces_.shapes[3];
  const Image image = video::LoadImage(faces_.images[3]);
  EXPECT_EQ(AsmSearch(back, image, truth), AsmSearch(model, image, truth));

  std::string bytes;
  {
    std::ifstream in(dir.path() / "m.asm", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(dir.path() / "cut.asm", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_NE(testing::ErrorOf([&] { LoadAsmModel(dir.path() / "cut.asm"); }).find("truncated"),
            std::string::npos);
  EXPECT_NE(
      testing::ErrorOf([&] { LoadAsmModel(kDefaultErtModel); }).find("not an avpuppet ASM model"),
      std::string::npos);
  // The tracker interface: an ASM behind --tracker asm, and a clear error without a model.
  LandmarkTrackerOptions options;
  options.backend = "asm";
  EXPECT_NE(options.Check().find("needs --tracker-model"), std::string::npos);
  options.model = dir.path() / "m.asm";
  EXPECT_NO_THROW(LandmarkTracker::Create(options));
}

TEST_P(Asm, SearchStaysNearTheAnnotationOnTrainingFaces) {
  // The paper's "ideal case": the faces the model was trained on, started at the annotation,
  // finest level only. Measured: mean NME 0.033 (2D) and 0.027 (1D) on 300-W; the drift is the
  // profiles' weakness on in-the-wild faces (see docs/measurements.md).
  const AsmModel model = Train();
  double error = 0.0;
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    const Image image = video::LoadImage(faces_.images[std::size_t(i)]);
    error += NormalisedMeanError(AsmSearch(model, image, faces_.shapes[std::size_t(i)], 0),
                                 faces_.shapes[std::size_t(i)]);
  }
  std::printf("%s profiles, from the annotation on training faces: mean NME %.4f\n",
              ProfileName(model.profile), error / n);
  EXPECT_LT(error / n, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Profiles, Asm, ::testing::Values(ProfileKind::k2D, ProfileKind::k1D),
                         [](const auto& p) { return std::string(ProfileName(p.param)); });

}  // namespace
}  // namespace avp::landmarks
