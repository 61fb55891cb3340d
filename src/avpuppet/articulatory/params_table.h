// Per-frame pose and articulatory parameters: the table `avpuppet params` writes and
// `avpuppet render` reads. One row per frame (ParamsCsvColumns() lists every column with its
// unit, for the sidecar; docs/formats.md is the same for people):
//   frame, face_id, timestamp, confidence, success    frame 0-based, face_id always 0, s, 0..1
//   pose_Tx, pose_Ty, pose_Tz                   mm, camera frame (x right, y down, z away from
//                                               the camera): where the face template's neck
//                                               pivot is (face_template.h)
//   pose_Rx, pose_Ry, pose_Rz                   radians: the head's absolute rotation in the
//                                               camera frame, not centred on anything
//                                               (FitHeadPose): OpenFace's names, order and
//                                               axes, camera_from_head = Rx Ry Rz; 0 0 0 faces
//                                               the camera
//   head_x, head_y, head_scale                  the head-to-image similarity: px, px/unit
//   jaw1, lips1, lips2, lips3, eyebrow          SD units of the speaker model
//   eyelid_l, eyelid_r                          the subject's own eyes: 0 open as at rest .. 1
//                                               closed (appearance map, or the lid landmarks)
//   tongue_jh, tongue_tb, tongue_td,            Badin's tongue parameters: jh is jaw1 (JH
//   tongue_ttv, tongue_tth                      follows the jaw); the others from the mouth's
//                                               appearance map, or 0 (rest) without one
//   fit_error                                   RMS model residual, % outer-eye-corner distance
//   mouth_interior                              px per column between the inner lips showing
//                                               the mouth's inside; 0 shut; empty: not measured
//   [x_0..x_67, y_0..y_67]                      landmarks (observed or model), optional, px
//   [mx_0..mx_67, my_0..my_67]                  model reconstruction when both are kept, px
//   [52 ARKit blendshapes, gaze_*]              the face state (face_state), 0..1 and radians
//   [driven_pose_Tx .. driven_tongue_tth]       with DrivenColumns::kBesideMeasured: the avatar's
//                                               channels after the manipulations; the measured
//                                               ones are then named measured_pose_Tx, ...
// Frames with success = 0 have empty cells after `success`; an eyelid or tongue cell is also
// empty where the appearance map could not read the frame (its crop left the image, say).
// Beside the table, its sidecar ("params.csv.json", io/table_sidecar.h, format
// "avpuppet-params-sidecar") records the units, the input and the camera the pose is in.
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/head_pose.h"
#include "avpuppet/core/face_controls.h"
#include "avpuppet/core/face_state.h"
#include "avpuppet/core/types.h"
#include "avpuppet/io/table_sidecar.h"

namespace avp::articulatory {

struct ParamsRecord {
  int frame = 0;
  double timestamp_s = 0.0;
  double confidence = 0.0;
  bool success = false;
  HeadPose pose;
  Similarity2 head_to_image;
  Parameters parameters{};
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  Eyelids eyelid{kUnknown, kUnknown};                               // closure; NaN: not measured
  Tongue tongue{kUnknown, kUnknown, kUnknown, kUnknown, kUnknown};  // jh = jaw1
  double fit_error = 0.0;
  // Pixels per column between the inner lips that show the mouth's inside or teeth
  // (appearance::MouthInteriorShown, measured on the video's frames): 0 for shut lips. NaN: not
  // measured (a landmark table, or no face); the table's mouth_interior column.
  double mouth_interior = kUnknown;
  bool has_landmarks = false;  // landmarks below were read or are to be written
  Shape68 landmarks;           // observed, image pixels
  bool has_reconstruction = false;
  Shape68 reconstruction;  // the model's shape from the parameters, image pixels
};

// Which landmark columns to write.
enum class LandmarkColumns {
  kNone,      // parameters only
  kObserved,  // x_/y_ = the tracked points
  kModel,     // x_/y_ = the model's reconstruction (denoised, the paper's "gold standard")
  kBoth,      // x_/y_ observed, mx_/my_ model
};

// The avatar's channels: the columns a manipulation can change and the avatar is driven by
// (pose_Tx .. pose_Rz, jaw1 .. eyebrow, eyelid_l, eyelid_r, tongue_jh .. tongue_tth; the head_*
// similarity, fit_error, mouth_interior and the landmarks are measurements only).
const std::vector<std::string>& AvatarChannelColumns();

// Whether the table reports what the avatar was driven with beside what was measured.
enum class DrivenColumns {
  kAbsent,  // the avatar's channels once, as measured, under their own names (`params`)
  // The measured ones renamed measured_<name> in place, and after every other column the same
  // channels after the manipulations, driven_<name> (`puppet --params-out`, `stimuli
  // --params-out`). Without manipulations both sets are equal. ReadParamsCsv reads the measured
  // set, so `render` re-renders such a table as measured (its own flags manipulate it again).
  kBesideMeasured,
};

// The table's columns in order, with their units: the layout above for these options.
std::vector<io::ColumnDoc> ParamsCsvColumns(LandmarkColumns landmarks, bool face_state = false,
                                            DrivenColumns driven = DrivenColumns::kAbsent);

inline constexpr const char* kParamsSidecarFormat = "avpuppet-params-sidecar";
inline constexpr int kParamsSidecarVersion = 1;

// What a params table's sidecar records besides its columns. Empty or 0: unknown.
struct ParamsMetadata {
  std::string source;                   // the input the parameters came from
  std::optional<ImageSize> frame_size;  // its video's frame size
  double fps = 0.0;                     // its video's frame rate (after any resampling)
  std::optional<Camera> camera;         // the camera pose_T* and pose_R* are expressed in
  std::string camera_origin;            // where that camera came from, in words
  std::string speaker;                  // the speaker model's speaker
  bool calibrated = false;              // the model was calibrated on this input
};

// Streams rows to `path` through a temporary file; the table appears only on Commit(), with its
// sidecar.
// With `face_state`, the face state the avatars are driven with follows the columns above: the
// 52 ARKit blendshapes by their names (kBlendshapeNames, 0..1) and the gaze (gaze_l_yaw,
// gaze_l_pitch, gaze_r_yaw, gaze_r_pitch, radians); its head motion and tongue are the table's
// pose and tongue columns already. Without it the layout is the one above, unchanged.
// With DrivenColumns::kBesideMeasured, each row's driven cells come from `driven`, the record
// after the manipulations (the same frame: its success is the record's).
class ParamsCsvWriter {
 public:
  ParamsCsvWriter(std::filesystem::path path, LandmarkColumns landmarks, bool face_state = false,
                  DrivenColumns driven = DrivenColumns::kAbsent);
  // Requires: `state` when the writer has face-state columns and the record has a face;
  // `driven` when it has driven columns.
  void Write(const ParamsRecord& record, const FaceState* state = nullptr,
             const ParamsRecord* driven = nullptr);
  // Writes the sidecar (with `metadata`) and renames the table and the sidecar into place.
  void Commit(const ParamsMetadata& metadata = {});

 private:
  io::TableWithSidecar file_;
  LandmarkColumns landmarks_;
  bool face_state_;
  DrivenColumns driven_;
  std::string row_;
};

// Reads a params table (today's, or one from before face_id). The columns frame, timestamp,
// success, the pose and head columns and the five parameters are required; face_id is not
// read; eyelid, tongue and landmark columns are read when present,
// face-state columns (ARKit names, gaze) are ignored; a table with measured_ and driven_ sets
// (DrivenColumns::kBesideMeasured) is read from its measured_ columns
// (empty eyelid and tongue cells: NaN). The table keeps no roll of its own for head_to_image:
// it is read as pose_Rz (the 3D fit's roll, within about a degree of the similarity's on
// near-frontal faces). Throws
// std::runtime_error naming the file and line for a missing column, a wrong cell count, a
// non-numeric or non-finite value, or frames that do not increase.
std::vector<ParamsRecord> ReadParamsCsv(const std::filesystem::path& path);

}  // namespace avp::articulatory
