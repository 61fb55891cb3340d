#include "avpuppet/articulatory/model_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "avpuppet/core/atomic_file.h"

namespace avp::articulatory {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "avpuppet-articulatory-model";

json PointsJson(const Eigen::VectorXd& v) {
  json points = json::array();
  for (int i = 0; i < kLandmarkCount; ++i) points.push_back({v[2 * i], v[2 * i + 1]});
  return points;
}

[[noreturn]] void Fail(const std::string& source, const std::string& message) {
  throw std::runtime_error(source + ": " + message);
}

double Number(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_number()) Fail(source, field + " must be a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) Fail(source, field + " is not finite");
  return x;
}

const json& Field(const json& object, const char* name, const std::string& source) {
  if (!object.is_object() || !object.contains(name)) Fail(source, std::string("missing ") + name);
  return object.at(name);
}

Eigen::VectorXd ReadPoints(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_array() || value.size() != kLandmarkCount)
    Fail(source, field + " must hold " + std::to_string(kLandmarkCount) + " [x, y] pairs");
  Eigen::VectorXd v(kCoordinateCount);
  for (int i = 0; i < kLandmarkCount; ++i) {
    const json& pair = value[static_cast<std::size_t>(i)];
    if (!pair.is_array() || pair.size() != 2)
      Fail(source, field + "[" + std::to_string(i) + "] must be [x, y]");
    v[2 * i] = Number(pair[0], source, field);
    v[2 * i + 1] = Number(pair[1], source, field);
  }
  return v;
}

}  // namespace

std::string ModelToJson(const ArticulatoryModel& model) {
  json j;
  j["format"] = kFormat;
  j["version"] = ArticulatoryModel::kFormatVersion;
  j["speaker"] = model.provenance.speaker;
  j["trained_on"] = {{"inputs", model.provenance.inputs},
                     {"frames", model.provenance.frames},
                     {"frames_rejected", model.provenance.frames_rejected},
                     {"created", model.provenance.created}};
  j["landmark_scheme"] = "ibug68";
  j["head_units"] =
      "head frame: outer eye corners (36, 45) 100 units apart on a horizontal line, x right, "
      "y down, origin at the mean of the stable points";
  j["stable_points"] = kStablePoints;
  j["mean"] = PointsJson(model.mean);
  json parameters = json::array();
  for (int k = 0; k < kParameterCount; ++k) {
    const std::span<const int> points = ParameterPoints(static_cast<Parameter>(k));
    parameters.push_back({{"name", kParameterNames[k]},
                          {"points", std::vector<int>(points.begin(), points.end())},
                          {"loading", PointsJson(model.loadings.col(k))},
                          {"variance_share", model.variance.share[k]}});
  }
  j["parameters"] = parameters;
  json rotations = json::array();
  for (int r = 0; r < kRotationCount; ++r)
    rotations.push_back({{"name", kRotationNames[r]},
                         {"points", json(kNoseRidgePoints)},
                         {"loading", PointsJson(model.rotation_loadings.col(r))},
                         {"variance_share", model.variance.rotation_share[r]}});
  j["rotations"] = rotations;
  j["variance"] = {{"total", model.variance.total_variance},
                   {"residual_share", model.variance.residual_share},
                   {"residual_components", model.variance.residual_components}};
  return j.dump(1) + "\n";
}

ArticulatoryModel ModelFromJson(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    Fail(source, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != kFormat)
    Fail(source, std::string("not an articulatory model (format is not \"") + kFormat + "\")");
  const json& version = Field(j, "version", source);
  if (!version.is_number_integer() || version.get<int>() != ArticulatoryModel::kFormatVersion)
    Fail(source, "model version " + version.dump() + " is not supported (this build reads " +
                     std::to_string(ArticulatoryModel::kFormatVersion) + ")");
  if (Field(j, "landmark_scheme", source) != "ibug68")
    Fail(source, "landmark scheme must be ibug68");
  if (Field(j, "stable_points", source) != json(kStablePoints))
    Fail(source, "stable_points differ from this build's");

  ArticulatoryModel model;
  try {
    model.provenance.speaker = Field(j, "speaker", source).get<std::string>();
    const json& trained = Field(j, "trained_on", source);
    model.provenance.inputs = Field(trained, "inputs", source).get<std::vector<std::string>>();
    model.provenance.frames = Field(trained, "frames", source).get<int>();
    model.provenance.frames_rejected = Field(trained, "frames_rejected", source).get<int>();
    model.provenance.created = Field(trained, "created", source).get<std::string>();
  } catch (const json::type_error& e) {
    Fail(source, std::string("bad trained_on field (") + e.what() + ")");
  }
  model.mean = ReadPoints(Field(j, "mean", source), source, "mean");
  const json& parameters = Field(j, "parameters", source);
  if (!parameters.is_array() || parameters.size() != kParameterCount)
    Fail(source, "parameters must list " + std::to_string(kParameterCount) + " entries");
  model.loadings.resize(kCoordinateCount, kParameterCount);
  for (int k = 0; k < kParameterCount; ++k) {
    const json& p = parameters[static_cast<std::size_t>(k)];
    const std::string name(kParameterNames[k]);
    if (Field(p, "name", source) != name)
      Fail(source, "parameter " + std::to_string(k) + " must be " + name);
    const std::span<const int> points = ParameterPoints(static_cast<Parameter>(k));
    if (Field(p, "points", source) != json(std::vector<int>(points.begin(), points.end())))
      Fail(source, name + " points differ from this build's");
    model.loadings.col(k) = ReadPoints(Field(p, "loading", source), source, name + ".loading");
    model.variance.share[k] = Number(Field(p, "variance_share", source), source, name);
  }
  const json& rotations = Field(j, "rotations", source);
  if (!rotations.is_array() || rotations.size() != kRotationCount)
    Fail(source, "rotations must list " + std::to_string(kRotationCount) + " entries");
  model.rotation_loadings.resize(kCoordinateCount, kRotationCount);
  for (int r = 0; r < kRotationCount; ++r) {
    const json& rotation = rotations[static_cast<std::size_t>(r)];
    const std::string name(kRotationNames[r]);
    if (Field(rotation, "name", source) != name)
      Fail(source, "rotation " + std::to_string(r) + " must be " + name);
    model.rotation_loadings.col(r) =
        ReadPoints(Field(rotation, "loading", source), source, name + ".loading");
    model.variance.rotation_share[r] =
        Number(Field(rotation, "variance_share", source), source, name);
  }
  const json& variance = Field(j, "variance", source);
  model.variance.total_variance = Number(Field(variance, "total", source), source, "total");
  model.variance.residual_share =
      Number(Field(variance, "residual_share", source), source, "residual_share");
  const json& components = Field(variance, "residual_components", source);
  if (!components.is_array()) Fail(source, "residual_components must be an array");
  for (const json& c : components)
    model.variance.residual_components.push_back(Number(c, source, "residual_components"));
  if (model.loadings.squaredNorm() == 0.0) Fail(source, "all loadings are zero");
  return model;
}

void SaveModel(const std::filesystem::path& path, const ArticulatoryModel& model) {
  WriteFileAtomically(path, ModelToJson(model));
}

ArticulatoryModel LoadModel(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read model " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return ModelFromJson(text.str(), path.string());
}

std::string FormatVarianceReport(const ArticulatoryModel& model) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  double sum = 0.0;
  out << "variance after rigid-motion removal (" << model.provenance.frames << " frames";
  if (model.provenance.frames_rejected > 0)
    out << ", " << model.provenance.frames_rejected << " outliers dropped";
  out << "):\n";
  for (int r = 0; r < kRotationCount; ++r)
    out << "  " << kRotationNames[r] << std::string(11 - kRotationNames[r].size(), ' ')
        << 100.0 * model.variance.rotation_share[r] << " %  (out-of-plane head rotation)\n";
  double rotation = 0.0;
  for (double share : model.variance.rotation_share) rotation += share;
  for (int k = 0; k < kParameterCount; ++k) {
    out << "  " << kParameterNames[k] << std::string(11 - kParameterNames[k].size(), ' ')
        << 100.0 * model.variance.share[k] << " %  ("
        << 100.0 * model.variance.share[k] / (1.0 - rotation) << " % without head rotation)\n";
    sum += model.variance.share[k];
  }
  out << "  together   " << 100.0 * sum << " %  (" << 100.0 * sum / (1.0 - rotation)
      << " % without head rotation)\n";
  out << "  residual   " << 100.0 * model.variance.residual_share << " %";
  if (!model.variance.residual_components.empty()) {
    out << " (its first components:";
    for (double c : model.variance.residual_components) out << " " << 100.0 * c << " %";
    out << " of it)";
  }
  out << "\n";
  return out.str();
}

}  // namespace avp::articulatory
