#include "avpuppet/articulatory/params_table.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "avpuppet/io/csv_reader.h"

namespace avp::articulatory {
namespace {

void AppendNumber(std::string& out, double value, int decimals) {
  char buf[64];
  auto result = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, decimals);
  if (result.ec != std::errc()) result = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, result.ptr);
}

constexpr int kPoseColumnCount = 9;
constexpr std::array<const char*, kPoseColumnCount> kPoseColumns = {
    "pose_Tx", "pose_Ty", "pose_Tz", "pose_Rx",   "pose_Ry",
    "pose_Rz", "head_x",  "head_y",  "head_scale"};

// The appearance columns: Eyelids::kChannels, then Tongue::kChannels.
constexpr int kAppearanceColumnCount = int(Eyelids::kChannels.size() + Tongue::kChannels.size());

// An empty cell for a value not measured.
void AppendOptional(std::string& out, double value, int decimals) {
  out += ',';
  if (std::isfinite(value)) AppendNumber(out, value, decimals);
}

int LandmarkSets(LandmarkColumns landmarks) {
  switch (landmarks) {
    case LandmarkColumns::kNone:
      return 0;
    case LandmarkColumns::kObserved:
    case LandmarkColumns::kModel:
      return 1;
    case LandmarkColumns::kBoth:
      return 2;
  }
  return 0;
}

constexpr const char* kMeasuredPrefix = "measured_";
constexpr const char* kDrivenPrefix = "driven_";

bool IsAvatarChannel(const std::string& name) {
  const std::vector<std::string>& c = AvatarChannelColumns();
  return std::find(c.begin(), c.end(), name) != c.end();
}

// The pose's cells: translation (mm, 2 decimals), then rotation (radians, 5).
void AppendPose(std::string& row, const HeadPose& p) {
  for (double v : {p.tx_mm, p.ty_mm, p.tz_mm}) {
    row += ',';
    AppendNumber(row, v, 2);
  }
  for (double v : {p.rx_rad, p.ry_rad, p.rz_rad}) {
    row += ',';
    AppendNumber(row, v, 5);
  }
}

// The avatar's channels of one record, in AvatarChannelColumns' order, as the row's cells.
void AppendAvatarChannels(std::string& row, const ParamsRecord& r) {
  AppendPose(row, r.pose);
  for (double v : r.parameters) {
    row += ',';
    AppendNumber(row, v, 4);
  }
  for (const auto& [member, name] : Eyelids::kChannels) AppendOptional(row, r.eyelid.*member, 4);
  for (const auto& [member, name] : Tongue::kChannels) AppendOptional(row, r.tongue.*member, 4);
}

// A column of the avatar's channels under its own name, else as the measured_ set has it; the
// error names the plain name.
std::size_t AvatarChannel(const io::CsvReader& csv, const std::string& name) {
  if (auto c = csv.FindColumn(name)) return *c;
  if (auto c = csv.FindColumn(kMeasuredPrefix + name)) return *c;
  return csv.Column(name);
}

constexpr const char* kGazeColumns[] = {"gaze_l_yaw", "gaze_l_pitch", "gaze_r_yaw", "gaze_r_pitch"};
constexpr int kFaceStateColumnCount = kBlendshapeCount + 4;

std::string Header(LandmarkColumns landmarks, bool face_state, DrivenColumns driven) {
  std::string h;
  for (const io::ColumnDoc& column : ParamsCsvColumns(landmarks, face_state, driven))
    (h += h.empty() ? "" : ",") += column.name;
  return h + "\n";
}

// What the speaker model's parameters mean, in ParameterNames' order.
constexpr const char* kParameterMeanings[kParameterCount] = {
    "jaw: positive opens it", "lips: positive rounds (narrows) them",
    "lower lip: positive closes the lips", "upper lip: positive raises it",
    "brows: positive raises them"};

void AppendShape(std::string& row, const Shape68& shape) {
  for (const Point2& p : shape.points) {
    row += ',';
    AppendNumber(row, p.x, 3);
  }
  for (const Point2& p : shape.points) {
    row += ',';
    AppendNumber(row, p.y, 3);
  }
}

// The bounds a value read from a table must keep: beyond them it is no measurement of a face in
// a video (a corrupted or hand-edited table), and is refused with its line and column.
struct Range {
  double lo, hi;
  const char* what;  // "|jaw1| <= 100 (speaker SDs)": the valid range, said in the error
};
constexpr Range kFrameRange = {0, 1e7, "0 to 10,000,000"};
constexpr Range kTimeRange = {0, 1e6, "0 to 1,000,000 s"};
constexpr Range kTranslationRange = {-1e5, 1e5, "within +-100,000 mm"};
constexpr Range kRotationRange = {-6.3, 6.3, "within +-2 pi rad"};
constexpr Range kPixelRange = {-1e6, 1e6, "within +-1,000,000 px"};
constexpr Range kScaleRange = {1e-6, 1e4, "above 0, at most 10,000 px per head unit"};
constexpr Range kControlRange = {-100, 100, "within +-100 (speaker SDs; eyelids and tongue alike)"};

double InRange(const io::CsvReader& csv, std::size_t column, const Range& range) {
  const double v = csv.Number(column);
  if (v < range.lo || v > range.hi) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", v);
    throw csv.Error(std::string(csv.header()[column]) + " = " + value + " is out of range (" +
                    range.what + ")");
  }
  return v;
}

// The columns of a struct's channels that a table has; an absent column or an empty cell reads
// as not measured.
template <class Controls, std::size_t N>
class OptionalColumns {
 public:
  OptionalColumns(const io::CsvReader& csv, const std::array<Channel<Controls>, N>& channels)
      : channels_(channels) {
    for (std::size_t k = 0; k < N; ++k) {
      const std::string name(channels[k].name);
      columns_[k] = csv.FindColumn(name);
      if (!columns_[k]) columns_[k] = csv.FindColumn(kMeasuredPrefix + name);
    }
  }
  void Read(const io::CsvReader& csv, Controls* out) const {
    for (std::size_t k = 0; k < N; ++k)
      out->*channels_[k].member = columns_[k] && !csv.Empty(*columns_[k])
                                      ? InRange(csv, *columns_[k], kControlRange)
                                      : ParamsRecord::kUnknown;
  }

 private:
  const std::array<Channel<Controls>, N>& channels_;
  std::array<std::optional<std::size_t>, N> columns_;
};

}  // namespace

const std::vector<std::string>& AvatarChannelColumns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c(kPoseColumns.begin(), kPoseColumns.begin() + 6);  // pose_T*, R*
    for (std::string_view name : kParameterNames) c.emplace_back(name);
    for (const auto& channel : Eyelids::kChannels) c.emplace_back(channel.name);
    for (const auto& channel : Tongue::kChannels) c.emplace_back(channel.name);
    return c;
  }();
  return columns;
}

std::vector<io::ColumnDoc> ParamsCsvColumns(LandmarkColumns landmarks, bool face_state,
                                            DrivenColumns driven) {
  std::vector<io::ColumnDoc> c = {
      {"frame", "index",
       "the frame's number in the video, 0-based (with --fps, in the resampled sequence)"},
      {"face_id", "index", "the face: always 0, one face per frame (OpenFace's column)"},
      {"timestamp", "s", "the frame's time from the start of the video"},
      {"confidence", "0..1", "the tracker's belief that the frame shows a face"},
      {"success", "0/1", "1: a face on this frame; 0: none, and the cells after are empty"},
      {"pose_Tx", "mm",
       "the head's position (the face template's neck pivot) in the camera frame: x, towards the "
       "image's right"},
      {"pose_Ty", "mm", "the head's position in the camera frame: y, down"},
      {"pose_Tz", "mm", "the head's position in the camera frame: z, away from the camera"},
      {"pose_Rx", "rad",
       "pitch: the head's absolute rotation in the camera frame (camera_from_head = Rx Ry Rz, "
       "OpenFace's order and axes; 0 faces the camera); positive nods down"},
      {"pose_Ry", "rad",
       "yaw, absolute as pose_Rx: positive turns to the subject's right (the nose tip moves "
       "left in the image)"},
      {"pose_Rz", "rad", "roll, absolute as pose_Rx: positive turns clockwise in the image"},
      {"head_x", "px",
       "the 2D head frame's origin (the mean of the eye corners and the nasion) in the image: x"},
      {"head_y", "px", "the 2D head frame's origin in the image: y"},
      {"head_scale", "px per head unit",
       "image pixels per head unit (the outer eye corners are 100 head units apart)"},
  };
  for (int k = 0; k < kParameterCount; ++k)
    c.push_back({std::string(kParameterNames[k]), "SD",
                 std::string(kParameterMeanings[k]) +
                     ", in standard deviations of the speaker model's training frames"});
  c.push_back({"eyelid_l", "0..1", "closure of the subject's left eye: 0 open as at rest, 1 shut"});
  c.push_back(
      {"eyelid_r", "0..1", "closure of the subject's right eye: 0 open as at rest, 1 shut"});
  c.push_back({"tongue_jh", "SD", "Badin's jaw height JH: jaw1"});
  c.push_back({"tongue_tb", "Badin units", "Badin's tongue body TB (-3..3, 0 at rest)"});
  c.push_back({"tongue_td", "Badin units", "Badin's tongue dorsum TD (-3..3, 0 at rest)"});
  c.push_back({"tongue_ttv", "Badin units", "Badin's tongue tip, vertical TTV (-3..3)"});
  c.push_back({"tongue_tth", "Badin units", "Badin's tongue tip, horizontal TTH (-3..3)"});
  c.push_back({"fit_error", "% canthal width",
               "RMS residual of the model's fit, in % of the outer-eye-corner distance"});
  c.push_back({"mouth_interior", "px per column",
               "pixels per column between the inner lips that show the mouth's inside or teeth: "
               "0 for shut lips; empty where not measured (a landmark table)"});
  const auto add_shape = [&](const char* x, const char* y, const std::string& what) {
    for (const char* axis : {x, y})
      for (int i = 0; i < kLandmarkCount; ++i)
        c.push_back({axis + std::to_string(i), "px",
                     std::string(axis == x ? "x (rightwards)" : "y (downwards)") + " of " + what +
                         " landmark the column's name numbers (iBUG 68 scheme), 0-based "
                         "image pixels"});
  };
  switch (landmarks) {
    case LandmarkColumns::kNone:
      break;
    case LandmarkColumns::kObserved:
      add_shape("x_", "y_", "the tracked");
      break;
    case LandmarkColumns::kModel:
      add_shape("x_", "y_", "the model's reconstruction of the");
      break;
    case LandmarkColumns::kBoth:
      add_shape("x_", "y_", "the tracked");
      add_shape("mx_", "my_", "the model's reconstruction of the");
      break;
  }
  if (face_state) {
    for (std::string_view name : kBlendshapeNames)
      c.push_back({std::string(name), "0..1", "the face state's ARKit blendshape weight"});
    c.push_back({kGazeColumns[0], "rad",
                 "the subject's left eye's gaze: yaw, positive towards the subject's left"});
    c.push_back({kGazeColumns[1], "rad", "the subject's left eye's gaze: pitch, positive up"});
    c.push_back({kGazeColumns[2], "rad",
                 "the subject's right eye's gaze: yaw, positive towards the subject's left"});
    c.push_back({kGazeColumns[3], "rad", "the subject's right eye's gaze: pitch, positive up"});
  }
  if (driven == DrivenColumns::kBesideMeasured) {
    std::vector<io::ColumnDoc> after;
    for (io::ColumnDoc& column : c) {
      if (!IsAvatarChannel(column.name)) continue;
      after.push_back(
          {kDrivenPrefix + column.name, column.unit,
           "after the manipulations (what the avatar was driven with): " + column.description});
      column.description = "as measured: " + column.description;
      column.name = kMeasuredPrefix + column.name;
    }
    c.insert(c.end(), after.begin(), after.end());
  }
  return c;
}

ParamsCsvWriter::ParamsCsvWriter(std::filesystem::path path, LandmarkColumns landmarks,
                                 bool face_state, DrivenColumns driven)
    : file_(std::move(path)), landmarks_(landmarks), face_state_(face_state), driven_(driven) {
  file_.Write(Header(landmarks_, face_state_, driven_));
}

void ParamsCsvWriter::Write(const ParamsRecord& r, const FaceState* state,
                            const ParamsRecord* driven) {
  const bool with_driven = driven_ == DrivenColumns::kBesideMeasured;
  if (with_driven && !driven)
    throw std::invalid_argument("ParamsCsvWriter: the driven record is needed for its columns");
  std::string& row = row_;
  row.clear();
  row += std::to_string(r.frame);
  row += ",0,";  // face_id: the one face
  AppendNumber(row, r.timestamp_s, 6);
  row += ',';
  AppendNumber(row, r.confidence, 4);
  row += r.success ? ",1" : ",0";
  // After the appearance columns: fit_error and mouth_interior.
  const int cells = kPoseColumnCount + kParameterCount + kAppearanceColumnCount + 2 +
                    LandmarkSets(landmarks_) * 2 * kLandmarkCount +
                    (face_state_ ? kFaceStateColumnCount : 0) +
                    (with_driven ? int(AvatarChannelColumns().size()) : 0);
  if (!r.success) {
    row.append(static_cast<std::size_t>(cells), ',');
  } else {
    AppendPose(row, r.pose);
    const Similarity2& s = r.head_to_image;
    for (double v : {s.tx, s.ty}) {
      row += ',';
      AppendNumber(row, v, 3);
    }
    row += ',';
    AppendNumber(row, s.scale, 6);
    for (double v : r.parameters) {
      row += ',';
      AppendNumber(row, v, 4);
    }
    for (const auto& [member, name] : Eyelids::kChannels) AppendOptional(row, r.eyelid.*member, 4);
    for (const auto& [member, name] : Tongue::kChannels) AppendOptional(row, r.tongue.*member, 4);
    row += ',';
    AppendNumber(row, r.fit_error, 4);
    AppendOptional(row, r.mouth_interior, 3);
    switch (landmarks_) {
      case LandmarkColumns::kNone:
        break;
      case LandmarkColumns::kObserved:
        AppendShape(row, r.landmarks);
        break;
      case LandmarkColumns::kModel:
        AppendShape(row, r.reconstruction);
        break;
      case LandmarkColumns::kBoth:
        AppendShape(row, r.landmarks);
        AppendShape(row, r.reconstruction);
        break;
    }
    if (face_state_) {
      if (!state)
        throw std::invalid_argument("ParamsCsvWriter: a face state is needed for its columns");
      for (double w : state->blendshapes) {
        row += ',';
        AppendNumber(row, w, 4);
      }
      for (double v : {state->left_eye.yaw, state->left_eye.pitch, state->right_eye.yaw,
                       state->right_eye.pitch}) {
        row += ',';
        AppendNumber(row, v, 5);
      }
    }
    if (with_driven) AppendAvatarChannels(row, *driven);
  }
  row += '\n';
  file_.Write(row);
}

void ParamsCsvWriter::Commit(const ParamsMetadata& m) {
  nlohmann::ordered_json j;
  j["format"] = kParamsSidecarFormat;
  j["version"] = kParamsSidecarVersion;
  j["frame_numbering"] = "0-based";
  if (!m.source.empty()) j["source"] = m.source;
  if (m.frame_size)
    j["frame_size"] = {
        {"width", m.frame_size->width}, {"height", m.frame_size->height}, {"unit", "px"}};
  if (m.fps > 0) j["fps"] = m.fps;
  if (m.camera)
    j["camera"] = {{"model", "pinhole"}, {"focal_px", m.camera->focal_px},
                   {"cx", m.camera->cx}, {"cy", m.camera->cy},
                   {"unit", "px"},       {"origin", m.camera_origin}};
  j["pose"] = {
      {"frame", "the camera's: x towards the image's right, y down, z away from the camera"},
      {"translation", "pose_T*: the face template's neck pivot, mm"},
      {"rotation",
       "pose_R*: absolute Euler angles in radians, camera_from_head = Rx(pose_Rx) Ry(pose_Ry) "
       "Rz(pose_Rz) (OpenFace's order); the head frame's axes are the camera's when the face "
       "looks straight into it"}};
  if (!m.speaker.empty() || m.calibrated)
    j["speaker_model"] = {{"speaker", m.speaker}, {"calibrated_on_input", m.calibrated}};
  file_.Commit(std::move(j), ParamsCsvColumns(landmarks_, face_state_, driven_));
}

std::vector<ParamsRecord> ReadParamsCsv(const std::filesystem::path& path) {
  io::CsvReader csv(path);
  const std::size_t frame = csv.Column("frame"), timestamp = csv.Column("timestamp"),
                    success = csv.Column("success");
  const std::optional<std::size_t> confidence = csv.FindColumn("confidence");
  std::array<std::size_t, kPoseColumnCount> pose{};
  for (int i = 0; i < kPoseColumnCount; ++i) pose[i] = AvatarChannel(csv, kPoseColumns[i]);
  std::array<std::size_t, kParameterCount> parameters{};
  for (int k = 0; k < kParameterCount; ++k)
    parameters[k] = AvatarChannel(csv, std::string(kParameterNames[k]));
  const std::optional<std::size_t> fit_error = csv.FindColumn("fit_error");
  const std::optional<std::size_t> mouth_interior = csv.FindColumn("mouth_interior");
  const OptionalColumns eyelid_columns(csv, Eyelids::kChannels);
  const OptionalColumns tongue_columns(csv, Tongue::kChannels);
  // Landmark columns: all 136 of a set, or none.
  const auto find_shape = [&](const char* x, const char* y) {
    std::optional<std::array<std::size_t, 2 * kLandmarkCount>> columns;
    if (!csv.FindColumn(std::string(x) + "0")) return columns;
    columns.emplace();
    for (int i = 0; i < kLandmarkCount; ++i) {
      (*columns)[2 * i] = csv.Column(x + std::to_string(i));
      (*columns)[2 * i + 1] = csv.Column(y + std::to_string(i));
    }
    return columns;
  };
  const auto observed = find_shape("x_", "y_");
  const auto model = find_shape("mx_", "my_");
  const auto read_shape = [&](const std::array<std::size_t, 2 * kLandmarkCount>& columns) {
    Shape68 shape;
    for (int i = 0; i < kLandmarkCount; ++i)
      shape[i] = {InRange(csv, columns[2 * i], kPixelRange),
                  InRange(csv, columns[2 * i + 1], kPixelRange)};
    return shape;
  };

  std::vector<ParamsRecord> records;
  while (csv.Next()) {
    ParamsRecord& r = records.emplace_back();
    const long long frame_number = csv.Integer(frame);
    if (frame_number < kFrameRange.lo || frame_number > kFrameRange.hi)
      throw csv.Error("frame = " + std::to_string(frame_number) + " is out of range (" +
                      kFrameRange.what + ")");
    r.frame = static_cast<int>(frame_number);
    if (records.size() > 1 && r.frame <= records[records.size() - 2].frame)
      throw csv.Error("frame " + std::to_string(r.frame) + " does not follow frame " +
                      std::to_string(records[records.size() - 2].frame));
    r.timestamp_s = InRange(csv, timestamp, kTimeRange);
    if (confidence) r.confidence = csv.Number(*confidence);
    r.success = csv.Flag(success);
    if (!r.success) continue;
    r.pose = {InRange(csv, pose[0], kTranslationRange), InRange(csv, pose[1], kTranslationRange),
              InRange(csv, pose[2], kTranslationRange), InRange(csv, pose[3], kRotationRange),
              InRange(csv, pose[4], kRotationRange),    InRange(csv, pose[5], kRotationRange)};
    r.head_to_image = {InRange(csv, pose[8], kScaleRange), r.pose.rz_rad,
                       InRange(csv, pose[6], kPixelRange), InRange(csv, pose[7], kPixelRange)};
    for (int k = 0; k < kParameterCount; ++k)
      r.parameters[k] = InRange(csv, parameters[k], kControlRange);
    eyelid_columns.Read(csv, &r.eyelid);
    tongue_columns.Read(csv, &r.tongue);
    if (fit_error) r.fit_error = csv.Number(*fit_error);
    if (mouth_interior && !csv.Cell(*mouth_interior).empty()) {
      r.mouth_interior = csv.Number(*mouth_interior);
      if (!(r.mouth_interior >= 0)) throw csv.BadValue(*mouth_interior);
    }
    if (observed) {
      r.has_landmarks = true;
      r.landmarks = read_shape(*observed);
    }
    if (model) {
      r.has_reconstruction = true;
      r.reconstruction = read_shape(*model);
    }
  }
  return records;
}

}  // namespace avp::articulatory
