// The articulatory stage as jobs: gather training shapes from whatever the user has (landmark
// tables, folders of .pts, videos tracked on the fly), and turn tracked frames into parameter
// rows with a model.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/core/types.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::articulatory {

// One input's frames: a landmark CSV (`avpuppet track` or OpenFace), a folder of .pts files
// (searched recursively), or a video / image folder / camera tracked on the fly.
struct LandmarkInput {
  std::string name;                  // the path as given
  std::vector<TrackRecord> records;  // in frame order; .pts files: one record each, success
  // The video's size and frame rate: known when the input was tracked here, or from a landmark
  // table's sidecar (io/landmark_csv.h) that records them.
  std::optional<video::StreamInfo> stream;
  std::optional<Camera> camera;  // the camera a landmark table's sidecar records for the pose
  std::string notice;            // one line: why a table's sidecar was not used; "" if none
};

enum class InputKind { kLandmarkCsv, kPtsFolder, kVideo };
// By extension and content: *.csv -> table; a folder holding .pts files -> annotations;
// anything else -> a video source.
InputKind ClassifyInput(const std::filesystem::path& path);

// Reads or tracks one input. Throws std::runtime_error with a one-line message naming the
// input (bad table, a .pts with the wrong point count, an undecodable video). A video's frames
// are also handed to `on_frame` as they are tracked.
LandmarkInput LoadLandmarkInput(const std::string& path, const tracking::TrackVideoOptions& video,
                                tracking::FaceTracker* tracker = nullptr,
                                const tracking::FrameCallback& on_frame = {});

// The successful frames of all inputs, in order.
std::vector<Shape68> SuccessfulShapes(const std::vector<LandmarkInput>& inputs);

// Where the camera a pose is expressed in came from.
enum class CameraOrigin {
  kGiven,      // the caller's (pipeline::ParamsOptions::camera)
  kImageSize,  // a video of the frame size the caller gave (params --image-size)
  kSidecar,    // the one a landmark table's sidecar records (avpuppet track)
  kVideo,      // the video's frame size: tracked here, or recorded without a camera
  kTrackMean,  // nothing known: the principal point at the track's mean head position
};

struct PoseCamera {
  Camera camera;
  CameraOrigin origin = CameraOrigin::kTrackMean;
};

// "the camera recorded in the table's sidecar", for messages and a params table's sidecar.
const char* Describe(CameraOrigin origin);

// The camera to express the pose in, the first of: VideoCamera of `image_size` when given; the
// camera the input's sidecar records; VideoCamera of the input's frame size when known; else
// the principal point at the mean head position of the track, with the focal length that puts
// the first face at kAssumedFaceDistanceMm (WithFocalForFace), as ParamsStream does.
PoseCamera CameraFor(const LandmarkInput& input, const ArticulatoryModel& model,
                     std::optional<ImageSize> image_size = std::nullopt);

// One frame through the model. A failed frame stays failed (no parameters). The pose is the 3D
// fit of the face template (FitHeadPose through `camera`) to the landmarks with the speech
// parameters' deformation taken out; head_to_image the model fit's 2D similarity. Eyelids and
// tongue come from `image` (the appearance maps' reading of this frame) where it measured them;
// otherwise the eyelids from the lid landmarks against the model's mean eye, and the tongue
// from the jaw alone (tb, td, ttv, tth at rest). tongue_jh is jaw1 either way.
ParamsRecord ComputeParams(const ArticulatoryModel& model, const TrackRecord& record,
                           const Camera& camera, const FitOptions& options,
                           const appearance::AppearanceReading* image = nullptr);

// Where a params table's eyelids and tongue come from, for the output's header line:
// "eyelids from the eye appearance map, tongue follows the jaw only (no tongue map)".
std::string AppearanceSources(const appearance::AppearanceModel* appearance);

}  // namespace avp::articulatory
