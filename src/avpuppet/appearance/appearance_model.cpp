#include "avpuppet/appearance/appearance_model.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "avpuppet/appearance/eyelids.h"
#include "avpuppet/appearance/json_fields.h"
#include "avpuppet/core/atomic_file.h"

namespace avp::appearance {
namespace {

using json_fields::Fail;
using json_fields::Field;
using json_fields::Integer;
using json_fields::Number;
using nlohmann::json;

constexpr const char* kFormat = "avpuppet-appearance-model";

Eigen::VectorXd ToVector(const std::vector<float>& v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) x[Eigen::Index(i)] = v[i];
  return x;
}

// The tongue map's boundary: its outputs are TongueShape's channels, in order.
std::vector<std::string> TongueOutputNames() {
  std::vector<std::string> names;
  for (const auto& channel : TongueShape::kChannels) names.emplace_back(channel.name);
  return names;
}
Eigen::VectorXd TongueToVector(const TongueShape& t) {
  Eigen::VectorXd v(Eigen::Index(TongueShape::kChannels.size()));
  for (std::size_t k = 0; k < TongueShape::kChannels.size(); ++k)
    v[Eigen::Index(k)] = t.*TongueShape::kChannels[k].member;
  return v;
}
TongueShape TongueFromVector(const Eigen::VectorXd& v) {
  TongueShape t;
  for (std::size_t k = 0; k < TongueShape::kChannels.size(); ++k)
    t.*TongueShape::kChannels[k].member = v[Eigen::Index(k)];
  return t;
}

struct Samples {
  std::vector<Eigen::VectorXd> x;
  std::vector<Eigen::VectorXd> y;
};

std::pair<LinearMap, MapReport> Train(const Samples& s, const std::vector<std::string>& outputs,
                                      const AppearanceTrainingOptions& options) {
  Eigen::MatrixXd x(Eigen::Index(s.x.size()), s.x.front().size());
  Eigen::MatrixXd y(Eigen::Index(s.y.size()), s.y.front().size());
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    x.row(Eigen::Index(i)) = s.x[i].transpose();
    y.row(Eigen::Index(i)) = s.y[i].transpose();
  }
  MapReport report = CrossValidateMap(x, y, outputs, {}, options.cv);
  return {FitLinearMap(x, y, report.ridge), std::move(report)};
}

json VectorJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

Eigen::VectorXd ReadVector(const json& j, Eigen::Index size, const std::string& source,
                           const std::string& field) {
  if (!j.is_array() || static_cast<Eigen::Index>(j.size()) != size)
    Fail(source, field + " must hold " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (Eigen::Index i = 0; i < size; ++i) v[i] = Number(j[std::size_t(i)], source, field);
  return v;
}

json MapJson(const LinearMap& m, const MapReport& r) {
  json weights = json::array();
  for (Eigen::Index k = 0; k < m.weights.rows(); ++k)
    weights.push_back(VectorJson(m.weights.row(k).transpose()));
  return {{"outputs", r.outputs},
          {"ridge", m.ridge},
          {"mean", VectorJson(m.mean)},
          {"scale", VectorJson(m.scale)},
          {"weights", weights},
          {"intercept", VectorJson(m.intercept)},
          {"cross_validation",
           {{"scheme", r.scheme}, {"samples", r.samples}, {"r2", r.r2}, {"rmse", r.rmse}}}};
}

void ReadMap(const json& j, int coefficients, int outputs, const std::string& source,
             const std::string& name, std::optional<LinearMap>* map,
             std::optional<MapReport>* report) {
  if (!j.contains(name) || j[name].is_null()) return;
  const json& m = j[name];
  const std::string where = source + ": " + name;
  LinearMap out;
  out.ridge = Number(Field(m, "ridge", where), where, "ridge");
  const json& weights = Field(m, "weights", where);
  if (!weights.is_array() || static_cast<int>(weights.size()) != outputs)
    Fail(where, "must map to " + std::to_string(outputs) + " outputs");
  const json& mean = Field(m, "mean", where);
  if (!mean.is_array() || static_cast<int>(mean.size()) != coefficients)
    Fail(where, "was trained on " + std::to_string(mean.size()) +
                    " coefficients, but its feature options give " + std::to_string(coefficients));
  out.mean = ReadVector(mean, coefficients, where, "mean");
  out.scale = ReadVector(Field(m, "scale", where), coefficients, where, "scale");
  out.weights.resize(outputs, coefficients);
  for (int k = 0; k < outputs; ++k)
    out.weights.row(k) =
        ReadVector(weights[std::size_t(k)], coefficients, where, "weights").transpose();
  out.intercept = ReadVector(Field(m, "intercept", where), outputs, where, "intercept");
  MapReport r;
  r.ridge = out.ridge;
  for (const json& o : Field(m, "outputs", where))
    r.outputs.push_back(json_fields::String(o, where, "outputs"));
  const json& cv = Field(m, "cross_validation", where);
  r.scheme = json_fields::String(Field(cv, "scheme", where), where, "scheme");
  r.samples = Integer(Field(cv, "samples", where), where, "samples");
  for (const json& v : Field(cv, "r2", where)) r.r2.push_back(Number(v, where, "r2"));
  for (const json& v : Field(cv, "rmse", where)) r.rmse.push_back(Number(v, where, "rmse"));
  if (static_cast<int>(r.outputs.size()) != outputs || static_cast<int>(r.r2.size()) != outputs ||
      static_cast<int>(r.rmse.size()) != outputs)
    Fail(where, "the report does not list every output");
  *map = std::move(out);
  *report = std::move(r);
}

}  // namespace

AppearanceModel TrainAppearance(const Selection& selection, const Annotations& annotations,
                                const AppearanceTrainingOptions& options) {
  Samples eyes, mouth;
  for (const SelectionItem& item : selection.items) {
    const auto it = annotations.labels.find(item.id);
    if (it == annotations.labels.end()) continue;
    const Label& label = it->second;
    if (item.region != Region::kMouth && label.eyelid) {
      eyes.x.push_back(ToVector(item.coefficients));
      eyes.y.push_back(Eigen::VectorXd::Constant(1, *label.eyelid));
    } else if (item.region == Region::kMouth && label.tongue) {
      mouth.x.push_back(ToVector(item.coefficients));
      mouth.y.push_back(TongueToVector(*label.tongue));
    }
  }
  const int need = std::max(options.min_labels, 3);
  const int eye_count = static_cast<int>(eyes.x.size()),
            mouth_count = static_cast<int>(mouth.x.size());
  if (eye_count < need && mouth_count < need)
    throw std::runtime_error("too few labels to train: " + std::to_string(eye_count) + " eye and " +
                             std::to_string(mouth_count) + " mouth items labelled, " +
                             std::to_string(need) + " needed for a map");
  AppearanceModel model;
  model.features = selection.features;
  if (eye_count >= need) {
    auto [map, report] = Train(eyes, {"eyelid"}, options);
    model.eyelid = std::move(map);
    model.eyelid_report = std::move(report);
  }
  if (mouth_count >= need) {
    auto [map, report] = Train(mouth, TongueOutputNames(), options);
    model.tongue = std::move(map);
    model.tongue_report = std::move(report);
  }
  return model;
}

std::string FormatAppearanceReport(const AppearanceModel& model) {
  std::string text;
  char line[160];
  for (const auto* r : {&model.eyelid_report, &model.tongue_report}) {
    if (!*r) continue;
    std::snprintf(line, sizeof line, "%s from %d labelled crops, ridge %g, %s cross-validation:\n",
                  (*r)->outputs.size() == 1 ? "eyelids" : "tongue", (*r)->samples, (*r)->ridge,
                  (*r)->scheme.c_str());
    text += line;
    for (std::size_t k = 0; k < (*r)->outputs.size(); ++k) {
      std::snprintf(line, sizeof line, "  %-11s R^2 %6.3f  RMSE %.3f\n", (*r)->outputs[k].c_str(),
                    (*r)->r2[k], (*r)->rmse[k]);
      text += line;
    }
  }
  if (!model.eyelid) text += "eyelids: no map (too few labels); the landmark estimate is used\n";
  if (!model.tongue) text += "tongue: no map (too few labels); the tongue follows the jaw\n";
  return text;
}

std::string AppearanceModelToJson(const AppearanceModel& model) {
  json j;
  j["format"] = kFormat;
  j["version"] = AppearanceModel::kFormatVersion;
  j["speaker"] = model.speaker;
  j["features"] = FeatureOptionsToJson(model.features);
  j["eyelid"] = model.eyelid ? MapJson(*model.eyelid, *model.eyelid_report) : json(nullptr);
  j["tongue"] = model.tongue ? MapJson(*model.tongue, *model.tongue_report) : json(nullptr);
  return j.dump(1) + "\n";
}

void SaveAppearanceModel(const std::filesystem::path& path, const AppearanceModel& model) {
  WriteFileAtomically(path, AppearanceModelToJson(model));
}

AppearanceModel LoadAppearanceModel(const std::filesystem::path& path) {
  const std::string source = path.string();
  const json j = json_fields::ParseFile(source);
  json_fields::CheckFormat(j, kFormat, AppearanceModel::kFormatVersion, source);
  AppearanceModel model;
  model.speaker = j.contains("speaker") ? json_fields::String(j["speaker"], source, "speaker") : "";
  model.features = FeatureOptionsFromJson(Field(j, "features", source), source);
  ReadMap(j, model.features.eye.Coefficients(), 1, source, "eyelid", &model.eyelid,
          &model.eyelid_report);
  ReadMap(j, model.features.mouth.Coefficients(), int(TongueShape::kChannels.size()), source,
          "tongue", &model.tongue, &model.tongue_report);
  if (!model.eyelid && !model.tongue) Fail(source, "holds no map");
  return model;
}

AppearanceReading EstimateAppearance(const AppearanceModel& model, const Image& image,
                                     const Shape68& shape, std::string* failures) {
  const FaceFeatures f = ExtractFeatures(image, shape, model.features);
  AppearanceReading state;
  state.eyes_measured = model.eyelid.has_value();
  state.tongue_measured = model.tongue.has_value();
  const auto failed = [&](Region r) {
    if (failures) {
      if (!failures->empty()) *failures += "; ";
      *failures += std::string(RegionName(r)) + ": " + f[r].reason;
    }
  };
  if (model.eyelid)
    for (Region r : {Region::kEyeLeft, Region::kEyeRight}) {
      if (!f[r].ok) {
        failed(r);
        continue;
      }
      const double v = model.eyelid->Apply(ToVector(f[r].coefficients))[0];
      state.eyelid.*EyelidOf(r) = std::clamp(v, 0.0, 1.0);
    }
  if (model.tongue) {
    if (f[Region::kMouth].ok) {
      state.tongue =
          TongueFromVector(model.tongue->Apply(ToVector(f[Region::kMouth].coefficients)));
      for (const auto& [member, name] : TongueShape::kChannels)
        state.tongue.*member =
            std::clamp(state.tongue.*member, -kTongueLabelLimit, kTongueLabelLimit);
    } else {
      failed(Region::kMouth);
    }
  }
  return state;
}

AppearanceReading AppearanceReader::Read(const Image& image, const Shape68& shape) {
  std::string failures;
  AppearanceReading state = EstimateAppearance(*model_, image, shape, &failures);
  if (!failures.empty() && unreadable_++ == 0) first_ = failures;
  return state;
}

std::string AppearanceReader::Summary() const {
  if (unreadable_ == 0) return "";
  return std::to_string(unreadable_) + (unreadable_ == 1 ? " frame" : " frames") +
         " unreadable (first: " + first_ + "); their eyelid or tongue cells are empty";
}

}  // namespace avp::appearance
