// The rules of the page's label updates, without sockets.
#include "avpuppet/annotate/annotation_api.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <stdexcept>

namespace avp::annotate {
namespace {

using appearance::Annotations;
using appearance::Region;
using nlohmann::json;

appearance::Selection TwoItems() {
  appearance::Selection s;
  appearance::SelectionItem eye;
  eye.id = "eye_l-000";
  eye.region = Region::kEyeLeft;
  eye.crop = "crops/eye_l-000.png";
  eye.landmark_eyelid = 0.2;
  appearance::SelectionItem mouth;
  mouth.id = "mouth-001";
  mouth.region = Region::kMouth;
  mouth.crop = "crops/mouth-001.png";
  s.items = {eye, mouth};
  s.digest = "d1";
  return s;
}

Annotations Prefilled() {
  Annotations a;
  a.selection_digest = "d1";
  a.labels["eye_l-000"] = {0.2, std::nullopt, "landmarks"};
  return a;
}

// The message ApplyLabelUpdates rejects `body` with ("" if it accepts it), checking that a
// rejected update leaves the annotations alone.
std::string RejectionOf(const std::string& body) {
  Annotations a = Prefilled();
  try {
    ApplyLabelUpdates(TwoItems(), body, &a);
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(a.labels.size(), 1u);
    EXPECT_EQ(a.labels.at("eye_l-000").source, "landmarks");
    return e.what();
  }
  return "";
}

TEST(ApplyLabelUpdates, SetsAnEyelidAsAPersonsLabel) {
  Annotations a = Prefilled();
  const auto ids = ApplyLabelUpdates(TwoItems(), R"({"eye_l-000": {"eyelid": 0.73}})", &a);
  EXPECT_EQ(ids, std::vector<std::string>{"eye_l-000"});
  EXPECT_DOUBLE_EQ(*a.labels.at("eye_l-000").eyelid, 0.73);
  EXPECT_FALSE(a.labels.at("eye_l-000").tongue);
  EXPECT_EQ(a.labels.at("eye_l-000").source, "person");
}

TEST(ApplyLabelUpdates, SetsAllFourTongueValues) {
  Annotations a = Prefilled();
  ApplyLabelUpdates(
      TwoItems(),
      R"({"mouth-001": {"tongue_tb": 1.5, "tongue_td": 0, "tongue_ttv": -0.75, "tongue_tth": 3}})",
      &a);
  const auto& label = a.labels.at("mouth-001");
  ASSERT_TRUE(label.tongue);
  EXPECT_EQ(*label.tongue, (TongueShape{1.5, 0.0, -0.75, 3.0}));
  EXPECT_FALSE(label.eyelid);
  EXPECT_EQ(label.source, "person");
  EXPECT_EQ(a.labels.at("eye_l-000").source, "landmarks");  // the others stay
}

TEST(ApplyLabelUpdates, RejectsWhatDoesNotFitWithAMessageNamingTheItem) {
  EXPECT_EQ(RejectionOf("{not json"), "request body is not JSON");
  EXPECT_NE(RejectionOf("[]"), "");
  EXPECT_NE(RejectionOf("{}"), "");
  EXPECT_EQ(RejectionOf(R"({"eye_l-999": {"eyelid": 0.5}})"),
            "item 'eye_l-999': no such item in the selection");
  EXPECT_EQ(RejectionOf(R"({"eye_l-000": {"eyelid": 1.5}})"),
            "item 'eye_l-000': eyelid must be a number in 0..1, not 1.5");
  EXPECT_NE(RejectionOf(R"({"eye_l-000": {"eyelid": -0.01}})"), "");
  EXPECT_NE(RejectionOf(R"({"eye_l-000": {"eyelid": "0.5"}})"), "");
  EXPECT_NE(RejectionOf(R"({"eye_l-000": {"eyelid": true}})"), "");
  EXPECT_NE(RejectionOf(R"({"eye_l-000": 0.5})"), "");
  EXPECT_NE(RejectionOf(R"({"eye_l-000": {}})"), "");
  EXPECT_NE(RejectionOf(R"({"eye_l-000": {"eyelid": 0.5, "source": "landmarks"}})"), "");
  EXPECT_NE(RejectionOf(R"({"eye_l-000": {"tongue_tb": 0.5}})"), "");
  EXPECT_NE(RejectionOf(R"({"mouth-001": {"eyelid": 0.5}})"), "");
  EXPECT_EQ(RejectionOf(R"({"mouth-001": {"tongue_tb": 1, "tongue_td": 0, "tongue_ttv": 0}})"),
            "item 'mouth-001': missing tongue_tth");
  EXPECT_EQ(
      RejectionOf(
          R"({"mouth-001": {"tongue_tb": 3.01, "tongue_td": 0, "tongue_ttv": 0, "tongue_tth": 0}})"),
      "item 'mouth-001': tongue_tb must be a number in -3..3, not 3.01");
}

TEST(ApplyLabelUpdates, CantTellIsAPersonsLabelWithNoValues) {
  Annotations a = Prefilled();
  ApplyLabelUpdates(TwoItems(),
                    R"({"mouth-001": {"not_visible": true}, "eye_l-000": {"not_visible": true}})",
                    &a);
  for (const char* id : {"mouth-001", "eye_l-000"}) {
    const appearance::Label& label = a.labels.at(id);
    EXPECT_TRUE(label.not_visible) << id;
    EXPECT_FALSE(label.eyelid || label.tongue) << id;
    EXPECT_EQ(label.source, "person");
  }
  EXPECT_EQ(json::parse(LabelsJson(a, {"mouth-001"}))["mouth-001"],
            json({{"not_visible", true}, {"source", "person"}}));
  EXPECT_NE(RejectionOf(R"({"mouth-001": {"not_visible": false}})"), "");
  EXPECT_NE(RejectionOf(R"({"eye_l-000": {"not_visible": true, "eyelid": 0.5}})"), "");
}

TEST(ApplyLabelUpdates, IsAllOrNothing) {
  EXPECT_NE(RejectionOf(R"({"eye_l-000": {"eyelid": 0.5}, "mouth-001": {"tongue_tb": 9}})"), "");
}

TEST(SelectionJson, ListsItemsWithCropUrlsAndCountsOnlyPersonLabels) {
  Annotations a = Prefilled();
  const json j = json::parse(SelectionJson(TwoItems(), a, "sel"));
  EXPECT_EQ(j["folder"], "sel");
  EXPECT_EQ(j["total"], 2);
  EXPECT_EQ(j["labelled"], 0);  // the pre-filled eyelid is not a person's label
  ASSERT_EQ(j["items"].size(), 2u);
  EXPECT_EQ(j["items"][0]["id"], "eye_l-000");
  EXPECT_EQ(j["items"][0]["region"], "eye_l");
  EXPECT_EQ(j["items"][0]["crop_url"], "/crops/eye_l-000.png");
  EXPECT_EQ(j["items"][0]["label"]["source"], "landmarks");
  EXPECT_DOUBLE_EQ(j["items"][0]["landmark_eyelid"].get<double>(), 0.2);
  EXPECT_TRUE(j["items"][1]["label"].is_null());
  EXPECT_TRUE(j["items"][1]["landmark_eyelid"].is_null());

  ApplyLabelUpdates(TwoItems(), R"({"eye_l-000": {"eyelid": 0.4}})", &a);
  EXPECT_EQ(json::parse(SelectionJson(TwoItems(), a, "sel"))["labelled"], 1);
  EXPECT_EQ(PersonLabelCount(a), 1);
}

}  // namespace
}  // namespace avp::annotate
