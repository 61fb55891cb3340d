// The real check that "DCT + linear map" reads the mouth: TaL lip-camera images with
// hand-placed inner-lip points (5 talkers, ~40 images each). The mouth patch is cut around the
// hand-placed corners (the same crop and DCT code as on faces), and the map from its 168
// coefficients to the inner-lip opening is trained on four talkers and tested on the fifth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "avpuppet/appearance/features.h"
#include "avpuppet/appearance/linear_map.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/io/deeplabcut_csv.h"
#include "avpuppet/video/image_io.h"

namespace avp::appearance {
namespace {

namespace fs = std::filesystem;

struct LipData {
  Eigen::MatrixXd x;        // one row of coefficients per image
  Eigen::MatrixXd opening;  // bottom-mid minus top-mid inner lip, over the corner distance
  std::vector<int> talker;
  int talkers = 0;
};

LipData LoadLips(const fs::path& dir, const FeatureOptions& options) {
  const io::DeepLabCutTable table = io::ReadDeepLabCutCsv(dir / "CollectedData_AW.csv");
  const std::size_t left = table.Part("leftLip"), right = table.Part("rightLip");
  const std::size_t top = table.Part("topmidinner"), bottom = table.Part("bottommidinner");
  std::vector<std::vector<float>> rows;
  std::vector<double> openings;
  std::map<std::string, int> talkers;
  LipData data;
  for (const io::DeepLabCutRow& row : table.rows) {
    const auto& l = row.parts[left];
    const auto& r = row.parts[right];
    if (!l || !r || !row.parts[top] || !row.parts[bottom]) continue;
    const std::string name = fs::path(row.image).filename().string();
    const Image image = video::LoadImage(dir / "images" / name);
    const Point2 across = *r - *l;
    const double width = std::hypot(across.x, across.y);
    const Point2 direction{across.x / width, across.y / width};
    // As on a face (RegionGeometry): between the corners across, at the middle of the inner lips
    // down, 70 units wide for a mouth about 50 wide.
    const Point2 corners = 0.5 * (*l + *r);
    const Point2 inner = 0.5 * (*row.parts[top] + *row.parts[bottom]);
    const Point2 down{-direction.y, direction.x};
    const Point2 centre =
        corners + ((inner.x - corners.x) * down.x + (inner.y - corners.y) * down.y) * down;
    const CropGeometry g = CenteredCrop(centre, direction, 1.4 * width, options.mouth);
    std::vector<float> patch;
    std::string reason;
    if (!CropPatch(image, g, Region::kMouth, options.mouth, &patch, &reason)) continue;
    rows.push_back(PatchFeatures(patch, options.mouth, options.normalise_contrast));
    const Point2 gap = *row.parts[bottom] - *row.parts[top];
    openings.push_back((gap.x * -direction.y + gap.y * direction.x) / width);
    const std::string speaker = name.substr(0, name.find('-'));
    data.talker.push_back(talkers.emplace(speaker, int(talkers.size())).first->second);
  }
  data.talkers = static_cast<int>(talkers.size());
  data.x.resize(Eigen::Index(rows.size()), options.mouth.Coefficients());
  data.opening.resize(Eigen::Index(rows.size()), 1);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t k = 0; k < rows[i].size(); ++k)
      data.x(Eigen::Index(i), Eigen::Index(k)) = rows[i][k];
    data.opening(Eigen::Index(i), 0) = openings[i];
  }
  return data;
}

class LipsTal : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto data = FindDataDir();
    if (!data || !fs::exists(*data / "lips_tal/CollectedData_AW.csv"))
      GTEST_SKIP()
          << "lips_tal data not found (set AVP_DATA_DIR or put ../shared/data beside the source)";
    dir_ = *data / "lips_tal";
  }
  fs::path dir_;
};

// Each talker's mean coefficients are subtracted first (CentreByGroup: it needs no labels, only
// the talker's images), which removes what differs between talkers at rest - lip colour, skin,
// the camera's placement - and leaves what the mouth does. Measured: R^2 0.61 with it, 0.26
// without; mixing all talkers in 5 random folds (each talker seen in training) gives 0.79 and
// 0.90. The threshold 0.5 asks the map to explain most of an unseen talker's opening.
TEST_F(LipsTal, DctPredictsTheInnerLipOpeningForAnUnseenTalker) {
  LipData data = LoadLips(dir_, FeatureOptions{});
  ASSERT_EQ(data.talkers, 5);
  ASSERT_GE(data.x.rows(), 190);
  const MapReport raw = CrossValidateMap(data.x, data.opening, {"opening"}, data.talker, {});
  CentreByGroup(&data.x, data.talker);
  const MapReport report = CrossValidateMap(data.x, data.opening, {"opening"}, data.talker, {});
  std::printf(
      "inner-lip opening from 168 mouth DCT coefficients, %d images, %s: R^2 %.3f, RMSE "
      "%.4f (opening SD %.4f); without per-talker centring R^2 %.3f\n",
      report.samples, report.scheme.c_str(), report.r2[0], report.rmse[0],
      std::sqrt((data.opening.array() - data.opening.mean()).square().mean()), raw.r2[0]);
  EXPECT_GT(report.r2[0], 0.5);
  EXPECT_GT(report.r2[0], raw.r2[0]);
}

}  // namespace
}  // namespace avp::appearance
