#include "avpuppet/appearance/selection_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <set>
#include <stdexcept>

#include "avpuppet/appearance/json_fields.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/message_text.h"

namespace avp::appearance {
namespace {

using json_fields::Fail;
using json_fields::Field;
using json_fields::Integer;
using json_fields::Number;
using json_fields::String;
using nlohmann::json;

constexpr const char* kSelectionFormat = "avpuppet-appearance-selection";
constexpr const char* kAnnotationsFormat = "avpuppet-appearance-annotations";
constexpr int kVersion = 1;

using json_fields::Digest;
using json_fields::ReadText;

json RegionJson(const RegionOptions& o) {
  return {{"width_units", o.width_units},
          {"patch_width", o.patch_width},
          {"patch_height", o.patch_height},
          {"block", o.block},
          {"min_source_height", o.min_source_height}};
}

RegionOptions ReadRegion(const json& j, const std::string& source, const std::string& name) {
  RegionOptions o;
  o.width_units = Number(Field(j, "width_units", source), source, name + ".width_units");
  o.patch_width = Integer(Field(j, "patch_width", source), source, name + ".patch_width");
  o.patch_height = Integer(Field(j, "patch_height", source), source, name + ".patch_height");
  o.block = Integer(Field(j, "block", source), source, name + ".block");
  o.min_source_height =
      Number(Field(j, "min_source_height", source), source, name + ".min_source_height");
  if (o.width_units <= 0 || o.patch_width < 2 || o.patch_height < 2 || o.block < 2 ||
      o.block > o.patch_width || o.block > o.patch_height)
    Fail(source, name + ": patch size and DCT block do not fit together");
  return o;
}

}  // namespace

json FeatureOptionsToJson(const FeatureOptions& f) {
  return {{"eye", RegionJson(f.eye)},
          {"mouth", RegionJson(f.mouth)},
          {"normalise_contrast", f.normalise_contrast}};
}

FeatureOptions FeatureOptionsFromJson(const json& j, const std::string& source) {
  FeatureOptions f;
  f.eye = ReadRegion(Field(j, "eye", source), source, "eye");
  f.mouth = ReadRegion(Field(j, "mouth", source), source, "mouth");
  const json& contrast = Field(j, "normalise_contrast", source);
  if (!contrast.is_boolean()) Fail(source, "normalise_contrast must be true or false");
  f.normalise_contrast = contrast.get<bool>();
  return f;
}

const SelectionItem* Selection::Find(const std::string& id) const {
  for (const SelectionItem& item : items)
    if (item.id == id) return &item;
  return nullptr;
}

Selection ReadSelection(const std::filesystem::path& dir) {
  return WithFileErrors(dir / "selection.json", [&] {
    const std::filesystem::path path = dir / "selection.json";
    const std::string source = path.string();
    const std::string text = ReadText(path);
    const json j = json_fields::ParseText(text, source);
    json_fields::CheckFormat(j, kSelectionFormat, kVersion, source);
    Selection s;
    s.features = FeatureOptionsFromJson(Field(j, "features", source), source);
    for (const json& input : Field(j, "inputs", source))
      s.inputs.push_back(String(input, source, "inputs"));
    s.frames_considered =
        Integer(Field(j, "frames_considered", source), source, "frames_considered");
    std::set<std::string> ids;
    for (const json& e : Field(j, "items", source)) {
      SelectionItem item;
      item.id = String(Field(e, "id", source), source, "id");
      const std::string where = source + ": item " + item.id;
      if (!ids.insert(item.id).second) Fail(source, "duplicate item id " + item.id);
      try {
        item.region = ParseRegion(String(Field(e, "region", source), source, "region"));
      } catch (const std::invalid_argument& error) {
        Fail(where, error.what());
      }
      item.input = String(Field(e, "input", source), source, "input");
      item.frame = Integer(Field(e, "frame", source), source, "frame");
      item.timestamp_s = Number(Field(e, "timestamp", source), source, "timestamp");
      item.crop = String(Field(e, "crop", source), source, "crop");
      const json& coefficients = Field(e, "coefficients", source);
      const int expected = s.features.For(item.region).Coefficients();
      if (!coefficients.is_array() || static_cast<int>(coefficients.size()) != expected)
        Fail(where, "has " + std::to_string(coefficients.size()) +
                        " coefficients, the features need " + std::to_string(expected));
      for (const json& c : coefficients)
        item.coefficients.push_back(static_cast<float>(Number(c, where, "coefficient")));
      if (e.contains("landmark_eyelid") && !e["landmark_eyelid"].is_null())
        item.landmark_eyelid = Number(e["landmark_eyelid"], where, "landmark_eyelid");
      s.items.push_back(std::move(item));
    }
    s.digest = Digest(text);
    return s;
  });
}

void WriteSelection(const std::filesystem::path& dir, Selection* s) {
  json j;
  j["format"] = kSelectionFormat;
  j["version"] = kVersion;
  j["features"] = FeatureOptionsToJson(s->features);
  j["inputs"] = s->inputs;
  j["frames_considered"] = s->frames_considered;
  json items = json::array();
  for (const SelectionItem& item : s->items) {
    json e = {{"id", item.id},
              {"region", std::string(RegionName(item.region))},
              {"input", item.input},
              {"frame", item.frame},
              {"timestamp", item.timestamp_s},
              {"crop", item.crop},
              {"coefficients", item.coefficients}};
    if (item.landmark_eyelid) e["landmark_eyelid"] = *item.landmark_eyelid;
    items.push_back(std::move(e));
  }
  j["items"] = std::move(items);
  const std::string text = j.dump(1) + "\n";
  WriteFileAtomically(dir / "selection.json", text);
  s->digest = Digest(text);
}

namespace {

void CheckLabel(const std::string& source, const Selection& selection, const std::string& id,
                const Label& label) {
  const SelectionItem* item = selection.Find(id);
  if (!item) Fail(source, "label for " + id + ", which is not in the selection");
  const bool eye = item->region != Region::kMouth;
  if (label.not_visible) {
    if (label.eyelid || label.tongue)
      Fail(source, id + " is marked not visible: it takes no values");
    return;
  }
  if (eye && label.tongue) Fail(source, id + " is an eye: it takes an eyelid label, not tongue");
  if (!eye && label.eyelid) Fail(source, id + " is a mouth item: it takes tongue labels");
  if (!label.eyelid && !label.tongue) Fail(source, id + " has an empty label");
  if (label.eyelid && !(*label.eyelid >= 0.0 && *label.eyelid <= 1.0))
    Fail(source, id + ": eyelid must be within 0..1");
  if (label.tongue)
    for (const auto& [member, name] : TongueShape::kChannels)
      if (!(std::abs(*label.tongue.*member) <= kTongueLabelLimit))
        Fail(source, id + ": " + name + " must be within -3..3");
}

}  // namespace

Annotations ReadAnnotations(const std::filesystem::path& dir, const Selection& selection) {
  return WithFileErrors(dir / "annotations.json", [&] {
    const std::string source = (dir / "annotations.json").string();
    const json j = json_fields::ParseFile(source);
    json_fields::CheckFormat(j, kAnnotationsFormat, kVersion, source);
    Annotations a;
    a.selection_digest = String(Field(j, "selection", source), source, "selection");
    if (a.selection_digest != selection.digest)
      Fail(source, "belongs to another selection (digest " + a.selection_digest +
                       ", selection.json " + selection.digest + ")");
    const json& labels = Field(j, "labels", source);
    if (!labels.is_object()) Fail(source, "labels must be an object keyed by item id");
    for (const auto& item : labels.items()) {
      const std::string& id = item.key();
      const json& e = item.value();
      Label label;
      const std::string where = source + ": " + id;
      if (e.contains("eyelid")) label.eyelid = Number(e["eyelid"], where, "eyelid");
      const auto& tongue = TongueShape::kChannels;
      if (std::any_of(tongue.begin(), tongue.end(),
                      [&](const auto& channel) { return e.contains(channel.name); })) {
        TongueShape& t = label.tongue.emplace();
        for (const auto& [member, name] : tongue)
          t.*member = Number(Field(e, name, where), where, name);
      }
      if (e.contains("not_visible")) {
        if (!e["not_visible"].is_boolean()) Fail(where, "not_visible must be true or false");
        label.not_visible = e["not_visible"].get<bool>();
      }
      label.source = e.contains("source") ? String(e["source"], where, "source") : "";
      CheckLabel(source, selection, id, label);
      a.labels[id] = label;
    }
    return a;
  });
}

void WriteAnnotations(const std::filesystem::path& dir, const Selection& selection,
                      const Annotations& a) {
  const std::string source = (dir / "annotations.json").string();
  if (a.selection_digest != selection.digest)
    Fail(source, "the annotations belong to another selection");
  json labels = json::object();
  for (const auto& [id, label] : a.labels) {
    CheckLabel(source, selection, id, label);
    json e;
    if (label.eyelid) e["eyelid"] = *label.eyelid;
    if (label.tongue)
      for (const auto& [member, name] : TongueShape::kChannels) e[name] = *label.tongue.*member;
    if (label.not_visible) e["not_visible"] = true;
    e["source"] = label.source;
    labels[id] = std::move(e);
  }
  const json j = {{"format", kAnnotationsFormat},
                  {"version", kVersion},
                  {"selection", a.selection_digest},
                  {"labels", std::move(labels)}};
  WriteFileAtomically(dir / "annotations.json", j.dump(1) + "\n");
}

}  // namespace avp::appearance
