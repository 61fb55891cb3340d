#include "avpuppet/annotate/annotation_api.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <stdexcept>

#include "avpuppet/annotate/item_error.h"

namespace avp::annotate {
namespace {

using appearance::Annotations;
using appearance::kTongueLabelLimit;
using appearance::Label;
using appearance::Region;
using appearance::Selection;
using appearance::SelectionItem;
using nlohmann::json;

bool IsEye(Region region) { return region == Region::kEyeLeft || region == Region::kEyeRight; }

json LabelToJson(const Label& label) {
  json j = json::object();
  if (label.eyelid) j["eyelid"] = *label.eyelid;
  if (label.tongue)
    for (const auto& [member, name] : TongueShape::kChannels) j[name] = *label.tongue.*member;
  if (label.not_visible) j["not_visible"] = true;
  j["source"] = label.source;
  return j;
}

json LabelOf(const Annotations& annotations, const std::string& id) {
  const auto it = annotations.labels.find(id);
  return it == annotations.labels.end() ? json(nullptr) : LabelToJson(it->second);
}

// A JSON value for the error message, shortened: the body comes from the network.
std::string Shown(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

double NumberIn(const std::string& id, const json& update, const char* key, double lo, double hi) {
  const auto it = update.find(key);
  if (it == update.end()) RejectItem(id, std::string("missing ") + key);
  const double value = it->is_number() ? it->get<double>() : 0.0;
  if (!it->is_number() || !(value >= lo && value <= hi)) {
    char range[64];
    std::snprintf(range, sizeof(range), "%g..%g", lo, hi);
    RejectItem(id, std::string(key) + " must be a number in " + range + ", not " + Shown(*it));
  }
  return value;
}

Label ParseLabel(const SelectionItem& item, const json& update) {
  if (!update.is_object()) RejectItem(item.id, "expected a label object, not " + Shown(update));
  // "Can't tell / not visible": that alone.
  if (const auto it = update.find("not_visible"); it != update.end()) {
    if (*it != true || update.size() != 1)
      RejectItem(item.id,
                 "a not-visible label is {\"not_visible\": true} alone, not " + Shown(update));
    Label label;
    label.not_visible = true;
    label.source = kPersonSource;
    return label;
  }
  const bool eye = IsEye(item.region);
  for (const auto& [key, value] : update.items()) {
    bool known = eye ? key == "eyelid" : false;
    for (const auto& channel : TongueShape::kChannels)
      known = known || (!eye && key == channel.name);
    if (!known)
      RejectItem(item.id,
                 "unexpected key '" + key + "' (" +
                     (eye ? "eye items take eyelid"
                          : "mouth items take tongue_tb, tongue_td, tongue_ttv, tongue_tth") +
                     ")");
  }
  Label label;
  label.source = kPersonSource;
  if (eye) {
    label.eyelid = NumberIn(item.id, update, "eyelid", 0.0, 1.0);
  } else {
    TongueShape& tongue = label.tongue.emplace();
    for (const auto& [member, name] : TongueShape::kChannels)
      tongue.*member = NumberIn(item.id, update, name, -kTongueLabelLimit, kTongueLabelLimit);
  }
  return label;
}

}  // namespace

int PersonLabelCount(const Annotations& annotations) {
  int n = 0;
  for (const auto& [id, label] : annotations.labels) n += label.source == kPersonSource;
  return n;
}

std::string SelectionJson(const Selection& selection, const Annotations& annotations,
                          const std::string& folder) {
  json items = json::array();
  for (const SelectionItem& item : selection.items) {
    json j;
    j["id"] = item.id;
    j["region"] = std::string(appearance::RegionName(item.region));
    j["input"] = item.input;
    j["frame"] = item.frame;
    j["timestamp_s"] = item.timestamp_s;
    j["crop_url"] = "/crops/" + item.id + ".png";
    j["label"] = LabelOf(annotations, item.id);
    j["landmark_eyelid"] = item.landmark_eyelid ? json(*item.landmark_eyelid) : json(nullptr);
    items.push_back(std::move(j));
  }
  json j;
  j["folder"] = folder;
  j["digest"] = selection.digest;
  j["total"] = selection.items.size();
  j["labelled"] = PersonLabelCount(annotations);
  j["tongue_limit"] = kTongueLabelLimit;
  j["items"] = std::move(items);
  return j.dump();
}

std::string LabelsJson(const Annotations& annotations, const std::vector<std::string>& ids) {
  json j = json::object();
  for (const std::string& id : ids) j[id] = LabelOf(annotations, id);
  return j.dump();
}

std::vector<std::string> ApplyLabelUpdates(const Selection& selection, std::string_view body,
                                           Annotations* annotations) {
  const json updates = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (updates.is_discarded()) throw std::invalid_argument("request body is not JSON");
  if (!updates.is_object() || updates.empty())
    throw std::invalid_argument("expected {\"ITEM_ID\": {label}, ...}");
  // Parse everything before touching `annotations`: one bad item rejects the whole request.
  std::vector<std::pair<std::string, Label>> parsed;
  for (const auto& [id, update] : updates.items()) {
    const SelectionItem* item = selection.Find(id);
    if (item == nullptr) RejectItem(id, "no such item in the selection");
    parsed.emplace_back(id, ParseLabel(*item, update));
  }
  std::vector<std::string> ids;
  for (auto& [id, label] : parsed) {
    annotations->labels[id] = std::move(label);
    ids.push_back(id);
  }
  return ids;
}

}  // namespace avp::annotate
