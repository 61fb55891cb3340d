#include "avpuppet/articulatory/model_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/message_text.h"

namespace avp::articulatory {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "avpuppet-articulatory-model";
constexpr const char* kPriorFormat = "avpuppet-generic-prior";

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

json ParseJson(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e400
    Fail(source, "not valid JSON (" + OneLine(e.what()) + ")");
  }
}

std::string ReadText(const std::filesystem::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(std::string("cannot read ") + what + " " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The version, landmark scheme and stable points a file must share with this build.
void CheckCompatible(const json& j, int version_wanted, const std::string& source) {
  const json& version = Field(j, "version", source);
  if (!version.is_number_integer() || version.get<int>() != version_wanted)
    Fail(source, "version " + version.dump() + " is not supported (this build reads " +
                     std::to_string(version_wanted) + ")");
  if (Field(j, "landmark_scheme", source) != "ibug68")
    Fail(source, "landmark scheme must be ibug68");
  if (Field(j, "stable_points", source) != json(kStablePoints))
    Fail(source, "stable_points differ from this build's");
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
  if (!model.provenance.adapted_from.empty())
    j["trained_on"]["adapted_from"] = model.provenance.adapted_from;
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
  const json j = ParseJson(text, source);
  if (!j.is_object() || j.value("format", "") != kFormat) {
    if (j.is_object() && j.value("format", "") == kPriorFormat)
      Fail(source,
           "a generic prior, not a speaker's model (give it as --model, where a prior is "
           "adapted to the speaker)");
    Fail(source, std::string("not an articulatory model (format is not \"") + kFormat + "\")");
  }
  CheckCompatible(j, ArticulatoryModel::kFormatVersion, source);

  ArticulatoryModel model;
  try {
    model.provenance.speaker = Field(j, "speaker", source).get<std::string>();
    const json& trained = Field(j, "trained_on", source);
    model.provenance.inputs = Field(trained, "inputs", source).get<std::vector<std::string>>();
    model.provenance.frames = Field(trained, "frames", source).get<int>();
    model.provenance.frames_rejected = Field(trained, "frames_rejected", source).get<int>();
    model.provenance.created = Field(trained, "created", source).get<std::string>();
    model.provenance.adapted_from = trained.value("adapted_from", "");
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
  return WithFileErrors(path,
                        [&] { return ModelFromJson(ReadText(path, "model"), path.string()); });
}

std::string PriorToJson(const GenericPrior& prior) {
  json j;
  j["format"] = kPriorFormat;
  j["version"] = GenericPrior::kFormatVersion;
  j["landmark_scheme"] = "ibug68";
  j["head_units"] =
      "head frame: outer eye corners (36, 45) 100 units apart on a horizontal line, x right, "
      "y down, origin at the mean of the stable points";
  j["stable_points"] = kStablePoints;
  j["strength_frames"] = prior.strength;
  j["rebuild"] = prior.rebuild;
  j["created"] = prior.created;
  json talkers = json::array();
  for (const PriorTalker& t : prior.talkers)
    talkers.push_back({{"name", t.name}, {"inputs", t.inputs}, {"frames", t.frames}});
  j["talkers"] = talkers;
  j["mean"] = PointsJson(prior.mean);
  // The upper triangle, row by row, to 6 significant digits: a tenth of the file, and far finer
  // than the tracker's noise.
  json rows = json::array();
  for (Eigen::Index r = 0; r < prior.covariance.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = r; c < prior.covariance.cols(); ++c) {
      char text[32];
      std::snprintf(text, sizeof text, "%.6g", prior.covariance(r, c));
      row.push_back(std::strtod(text, nullptr));
    }
    rows.push_back(row);
  }
  // Every other field as the model file is laid out, then the rows, one per line.
  std::string text = j.dump(1);
  text.erase(text.find_last_of('}'));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  text += ",\n \"covariance_upper\": [\n";
  for (std::size_t r = 0; r < rows.size(); ++r)
    text += "  " + rows[r].dump() + (r + 1 < rows.size() ? ",\n" : "\n");
  return text + " ]\n}\n";
}

GenericPrior PriorFromJson(const std::string& text, const std::string& source) {
  const json j = ParseJson(text, source);
  if (!j.is_object() || j.value("format", "") != kPriorFormat)
    Fail(source, std::string("not a generic prior (format is not \"") + kPriorFormat + "\")");
  CheckCompatible(j, GenericPrior::kFormatVersion, source);
  GenericPrior prior;
  try {
    prior.rebuild = j.value("rebuild", "");
    prior.created = j.value("created", "");
    const json& talkers = Field(j, "talkers", source);
    if (!talkers.is_array() || talkers.empty()) Fail(source, "talkers must be a non-empty array");
    for (const json& t : talkers)
      prior.talkers.push_back({Field(t, "name", source).get<std::string>(),
                               Field(t, "inputs", source).get<std::vector<std::string>>(),
                               Field(t, "frames", source).get<int>()});
  } catch (const json::exception& e) {
    Fail(source, std::string("bad talkers field (") + e.what() + ")");
  }
  prior.strength = Number(Field(j, "strength_frames", source), source, "strength_frames");
  if (prior.strength < 0.0) Fail(source, "strength_frames must be >= 0");
  prior.mean = ReadPoints(Field(j, "mean", source), source, "mean");
  const json& rows = Field(j, "covariance_upper", source);
  if (!rows.is_array() || rows.size() != kCoordinateCount)
    Fail(source, "covariance_upper must hold " + std::to_string(kCoordinateCount) + " rows");
  prior.covariance.resize(kCoordinateCount, kCoordinateCount);
  for (int r = 0; r < kCoordinateCount; ++r) {
    const json& row = rows[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != static_cast<std::size_t>(kCoordinateCount - r))
      Fail(source, "covariance_upper row " + std::to_string(r) + " must hold " +
                       std::to_string(kCoordinateCount - r) + " numbers");
    for (int c = r; c < kCoordinateCount; ++c)
      prior.covariance(r, c) = prior.covariance(c, r) =
          Number(row[static_cast<std::size_t>(c - r)], source, "covariance_upper");
  }
  for (int r = 0; r < kCoordinateCount; ++r)
    if (!(prior.covariance(r, r) >= 0.0))
      Fail(source, "covariance_upper has a negative variance in row " + std::to_string(r));
  if (!(prior.covariance.trace() > 0.0)) Fail(source, "covariance_upper has no variance");
  return prior;
}

void SavePrior(const std::filesystem::path& path, const GenericPrior& prior) {
  WriteFileAtomically(path, PriorToJson(prior));
}

GenericPrior LoadPrior(const std::filesystem::path& path) {
  return WithFileErrors(path,
                        [&] { return PriorFromJson(ReadText(path, "prior"), path.string()); });
}

bool IsPriorFile(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return false;
  try {
    const json j = json::parse(ReadText(path, "prior"));
    return j.is_object() && j.value("format", "") == kPriorFormat;
  } catch (const std::exception&) {
    return false;
  }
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
