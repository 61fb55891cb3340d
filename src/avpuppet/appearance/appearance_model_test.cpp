#include "avpuppet/appearance/appearance_model.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::appearance {
namespace {

// A selection whose labels are linear in the coefficients, as a person's would roughly be.
Selection MakeSelection(int eyes, int mouths, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  Selection s;
  s.inputs = {"clip.mpg"};
  s.frames_considered = 5000;
  for (int i = 0; i < eyes + mouths; ++i) {
    SelectionItem item;
    item.region = i < eyes ? (i % 2 ? Region::kEyeLeft : Region::kEyeRight) : Region::kMouth;
    item.id = std::string(RegionName(item.region)) + "-" + std::to_string(i);
    item.frame = i * 3;
    item.timestamp_s = i * 0.12;
    item.crop = "crops/" + item.id + ".png";
    item.coefficients.resize(std::size_t(s.features.For(item.region).Coefficients()));
    for (float& c : item.coefficients) c = g(rng);
    if (item.region != Region::kMouth) item.landmark_eyelid = 0.1;
    s.items.push_back(std::move(item));
  }
  return s;
}

Annotations Labels(const Selection& s) {
  Annotations a;
  a.selection_digest = s.digest;
  for (const SelectionItem& item : s.items) {
    const auto& c = item.coefficients;
    Label label;
    label.source = "person";
    if (item.region == Region::kMouth)
      label.tongue = TongueShape{0.5 * c[0], -0.4 * c[1] + 0.3 * c[2], 0.2 * c[3], 0.1 * c[4]};
    else
      label.eyelid = std::clamp(0.5 + 0.1 * c[0] - 0.05 * c[5], 0.0, 1.0);
    a.labels[item.id] = label;
  }
  return a;
}

TEST(SelectionFile, RoundTripsAndDigestTiesTheAnnotations) {
  testing::TempDir dir;
  Selection s = MakeSelection(6, 4, 1);
  WriteSelection(dir.path(), &s);
  const Selection back = ReadSelection(dir.path());
  EXPECT_EQ(back.digest, s.digest);
  ASSERT_EQ(back.items.size(), 10u);
  EXPECT_EQ(back.items[3].coefficients, s.items[3].coefficients);
  EXPECT_EQ(back.items[1].region, Region::kEyeLeft);
  EXPECT_EQ(back.items[9].landmark_eyelid, std::nullopt);
  WriteAnnotations(dir.path(), back, Labels(back));
  const Annotations a = ReadAnnotations(dir.path(), back);
  EXPECT_EQ(a.labels.size(), 10u);
  EXPECT_EQ(a.labels.at("mouth-7").tongue->tb, Labels(back).labels.at("mouth-7").tongue->tb);
  // A new selection in the same folder: the old annotations no longer fit it.
  Selection other = MakeSelection(6, 4, 2);
  WriteSelection(dir.path(), &other);
  EXPECT_NE(testing::ErrorOf([&] {
              ReadAnnotations(dir.path(), ReadSelection(dir.path()));
            }).find("belongs to another selection"),
            std::string::npos);
}

TEST(SelectionFile, BadLabelsNameTheItem) {
  testing::TempDir dir;
  Selection s = MakeSelection(2, 2, 3);
  WriteSelection(dir.path(), &s);
  Annotations a;
  a.selection_digest = s.digest;
  a.labels["mouth-2"].eyelid = 0.5;
  EXPECT_NE(
      testing::ErrorOf([&] { WriteAnnotations(dir.path(), s, a); }).find("mouth-2 is a mouth item"),
      std::string::npos);
  a.labels.clear();
  a.labels["eye_r-0"].eyelid = 1.5;
  EXPECT_NE(testing::ErrorOf([&] { WriteAnnotations(dir.path(), s, a); }).find("within 0..1"),
            std::string::npos);
  a.labels.clear();
  a.labels["eye_r-99"].eyelid = 0.5;
  EXPECT_NE(
      testing::ErrorOf([&] { WriteAnnotations(dir.path(), s, a); }).find("not in the selection"),
      std::string::npos);
  a.labels.clear();
  a.labels["mouth-3"].tongue = TongueShape{0, 0, 4, 0};
  EXPECT_NE(testing::ErrorOf([&] {
              WriteAnnotations(dir.path(), s, a);
            }).find("tongue_ttv must be within"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "annotations.json"));
}

// "Can't tell / not visible": kept as such, with no values, and left out of training.
TEST(SelectionFile, NotVisibleItemsRoundTripAndAreNotTrainedOn) {
  testing::TempDir dir;
  Selection s = MakeSelection(40, 30, 7);
  WriteSelection(dir.path(), &s);
  Annotations a = Labels(s);
  int hidden = 0;
  for (const SelectionItem& item : s.items)
    if (item.region == Region::kMouth && hidden < 26) {
      a.labels[item.id] = Label{.source = "person", .not_visible = true};
      ++hidden;
    }
  WriteAnnotations(dir.path(), s, a);
  const Annotations back = ReadAnnotations(dir.path(), s);
  int read_hidden = 0;
  for (const auto& [id, label] : back.labels) {
    if (!label.not_visible) continue;
    ++read_hidden;
    EXPECT_FALSE(label.eyelid || label.tongue) << id;
  }
  EXPECT_EQ(read_hidden, 26);
  // 4 mouth labels are left: too few for a tongue map; the eyes still get theirs.
  const AppearanceModel model = TrainAppearance(s, back, {});
  EXPECT_TRUE(model.eyelid);
  EXPECT_FALSE(model.tongue);
  // Not visible and a value at once is a contradiction.
  a.labels[s.items.back().id].tongue = TongueShape{0, 0, 0, 0};
  a.labels[s.items.back().id].not_visible = true;
  EXPECT_NE(testing::ErrorOf([&] {
              WriteAnnotations(dir.path(), s, a);
            }).find("is marked not visible: it takes no values"),
            std::string::npos);
}

TEST(SelectionFile, WrongCoefficientCountIsAnError) {
  testing::TempDir dir;
  Selection s = MakeSelection(2, 2, 4);
  s.items[2].coefficients.pop_back();
  WriteSelection(dir.path(), &s);
  EXPECT_NE(testing::ErrorOf([&] {
              ReadSelection(dir.path());
            }).find("item mouth-2: has 167 coefficients, the features need 168"),
            std::string::npos);
}

TEST(AppearanceModel, TrainsReportsAndRoundTrips) {
  testing::TempDir dir;
  Selection s = MakeSelection(600, 400, 5);
  WriteSelection(dir.path(), &s);
  const AppearanceModel model = TrainAppearance(s, Labels(s), {});
  ASSERT_TRUE(model.eyelid && model.tongue);
  EXPECT_GT(model.eyelid_report->r2[0], 0.7);
  EXPECT_GT(model.tongue_report->r2[0], 0.7);
  EXPECT_NE(FormatAppearanceReport(model).find("tongue_tb"), std::string::npos);
  SaveAppearanceModel(dir.path() / "m.json", model);
  const AppearanceModel back = LoadAppearanceModel(dir.path() / "m.json");
  EXPECT_EQ(AppearanceModelToJson(back), AppearanceModelToJson(model));
  EXPECT_EQ(back.tongue->weights, model.tongue->weights);
}

TEST(AppearanceModel, OnlyMapsWithEnoughLabels) {
  Selection s = MakeSelection(40, 30, 6);
  Annotations a = Labels(s);
  for (const SelectionItem& item : s.items)
    if (item.region == Region::kMouth) a.labels.erase(item.id);
  const AppearanceModel model = TrainAppearance(s, a, {});
  EXPECT_TRUE(model.eyelid);
  EXPECT_FALSE(model.tongue);
  EXPECT_NE(FormatAppearanceReport(model).find("the tongue follows the jaw"), std::string::npos);
  a.labels.clear();
  EXPECT_NE(testing::ErrorOf([&] { TrainAppearance(s, a, {}); }).find("too few labels"),
            std::string::npos);
}

TEST(AppearanceModel, ModelWithOtherCoefficientCountsIsRejected) {
  testing::TempDir dir;
  Selection s = MakeSelection(40, 30, 7);
  AppearanceModel model = TrainAppearance(s, Labels(s), {});
  model.features.mouth.block = 12;  // claims 143 coefficients, holds maps for 168
  SaveAppearanceModel(dir.path() / "m.json", model);
  EXPECT_NE(testing::ErrorOf([&] {
              LoadAppearanceModel(dir.path() / "m.json");
            }).find("tongue: was trained on 168 coefficients, but its feature options give 143"),
            std::string::npos);
  std::ofstream(dir.path() / "bad.json") << "{\"format\": \"something-else\"}";
  EXPECT_NE(testing::ErrorOf([&] {
              LoadAppearanceModel(dir.path() / "bad.json");
            }).find("not an avpuppet-appearance-model file"),
            std::string::npos);
}

}  // namespace
}  // namespace avp::appearance
