// The parameter pipeline: a speaker's video -> tracked landmarks -> the speaker's articulatory
// model (given, or calibrated on the video itself) -> each frame's fit, with the eyelids and
// tongue read from the pixels by the appearance maps -> one ParamsRecord per frame.
//
// Two forms:
//  - ParamsForInput (batch) keeps the whole track. It is the form that can calibrate (the model
//    needs every frame first) and the one for landmark tables (a CSV from `avpuppet track`, or a
//    folder of .pts files), whose camera comes from the whole track.
//  - ParamsStream (streaming) needs the model and a video, and hands each frame's record to the
//    caller as soon as it is fitted: nothing accumulates but the landmarks, and the caller can
//    stop it. On the same video, with the same model and options, both forms give the same
//    records.
//
// Thread safety: each call uses the FaceTracker it is given, which one thread at a time may use;
// separate calls with separate trackers may run at once.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/calibration.h"
#include "avpuppet/articulatory/generic_prior.h"
#include "avpuppet/articulatory/head_pose.h"
#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/core/types.h"
#include "avpuppet/io/landmark_csv.h"
#include "avpuppet/tracking/track_video.h"
#include "avpuppet/video/video_source.h"

namespace avp::pipeline {

struct ParamsOptions {
  // Resample a video to this frame rate (frames per second); 0 keeps the source's.
  double resample_fps = 0.0;
  // The speaker's model (not owned); null: calibrated on the input itself (batch only).
  const articulatory::ArticulatoryModel* model = nullptr;
  // How that calibration uses a generic prior (generic_prior.h): by default a short input
  // adapts from the built-in one.
  articulatory::PriorChoice prior;
  // Appearance maps (not owned; videos only) for the eyelids and tongue; null: the eyelids from
  // the lid landmarks, the tongue follows the jaw.
  const appearance::AppearanceModel* appearance = nullptr;
  // Each frame's fit: the bound (SD units) and the ridge prior on the parameters.
  articulatory::FitOptions fit;
  // The camera the head pose is expressed in (pose_T* in mm, and the perspective FitHeadPose
  // undoes); unset: articulatory::CameraFor's (a video's: the principal point at the image
  // centre, the focal length that puts the first face at kAssumedFaceDistanceMm; for a landmark
  // table the camera its sidecar records, else at the track's mean head position).
  std::optional<articulatory::Camera> camera;
  // The frame size of the video a landmark table came from (params --image-size): the camera is
  // then that video's (articulatory::VideoCamera), whatever the table's sidecar says. `camera`
  // wins over it.
  std::optional<articulatory::ImageSize> image_size;

  // Empty if valid, else a one-line reason.
  std::string Check() const;
};

// The whole track of one input.
struct ParamsTrack {
  articulatory::LandmarkInput input;              // the input's frames (landmarks), in order
  articulatory::ArticulatoryModel model;          // options.model, or calibrated on the input
  bool calibrated = false;                        // `model` was trained on this input
  long long faces = 0;                            // frames with a face
  std::vector<articulatory::ParamsRecord> track;  // one per frame of `input`
  articulatory::PoseCamera camera;                // what the poses are expressed in
  std::string appearance_notice;                  // frames the maps could not read; "" if none
};

// What a batch needs of an input's pixels, read in one pass: the landmarks of every frame and,
// for a video, what the appearance maps read and the mouth's inside (appearance/
// mouth_interior.h). Fitting needs only this, so a job that calibrates on several inputs first
// (stimuli: one model per speaker) tracks each input once.
struct TrackedInput {
  articulatory::LandmarkInput input;                    // the input's frames, in order
  std::vector<appearance::AppearanceReading> readings;  // per frame, with options.appearance
  std::vector<double> interior;                         // per frame of a video
  std::string appearance_notice;                        // frames the maps could not read
};

// What `avpuppet track` records in its table's sidecar (io/landmark_csv.h) for `name`'s track:
// the video's frame size and frame rate, and the camera this pipeline computes the head pose of
// that video with (articulatory::VideoCamera, from the first face in `records`), so that the
// table gives the pose its video gives.
io::TrackMetadata TrackMetadataFor(const std::string& name, const video::StreamInfo& stream,
                                   const std::vector<TrackRecord>& records);

// The first half of ParamsForInput: reads or tracks the input (same requirements and errors,
// but no face at all is not an error here).
TrackedInput TrackInput(const std::string& path, const ParamsOptions& options,
                        tracking::FaceTracker* tracker,
                        const tracking::FrameCallback& on_frame = {});

// The second half: calibrates a model on the input unless options.model is given, and fits
// every frame. options.appearance must be what TrackInput was given. Throws
// std::runtime_error (naming the input) if no frame has a face.
ParamsTrack FitInput(TrackedInput tracked, const ParamsOptions& options);

// Batch: reads (landmark table, .pts folder) or tracks (video, with `tracker`) the input,
// calibrates a model on it unless options.model is given, and fits every frame. `on_frame` sees
// every decoded frame of a video with its tracking result before the fit, and stops the tracking
// (keeping the frames so far) by returning false.
// Requires: `tracker` for a video. Throws std::invalid_argument for bad options, appearance maps
// on a landmark table, or a video without a tracker; std::runtime_error (one line, naming the
// input) for an input that cannot be read or has no face in any frame.
// FitInput(TrackInput(...)).
ParamsTrack ParamsForInput(const std::string& path, const ParamsOptions& options,
                           tracking::FaceTracker* tracker,
                           const tracking::FrameCallback& on_frame = {});

// Called with each decoded frame and its parameters, in order; return false to stop.
using ParamsCallback =
    std::function<bool(const Frame& frame, const articulatory::ParamsRecord& record)>;

struct StreamSummary {
  int frames = 0;                   // frames fitted and handed to the callback
  int faces = 0;                    // of them, frames with a face
  articulatory::PoseCamera camera;  // what the poses are expressed in (once a face was seen)
  bool stopped = false;             // the callback returned false before the end of the video
  std::string appearance_notice;    // frames the maps could not read; "" if none
};

// What a params table's sidecar (articulatory/params_table.h) records of a batch's parameters:
// the input, its video's frame size and rate when known, the camera, the model's speaker.
articulatory::ParamsMetadata ParamsMetadataOf(const ParamsTrack& params);

// Streaming: one video, tracked and fitted frame by frame.
class ParamsStream {
 public:
  // Opens the video, so that Info() is known before the first frame. Requires options.model.
  // Throws std::invalid_argument for bad options or no model, std::runtime_error for a video
  // that cannot be opened. `tracker` must outlive the stream. `wrap`, when given, is handed the
  // opened source and returns the one to read (live::RealtimeSource paces a file as a camera).
  using SourceWrapper =
      std::function<std::unique_ptr<video::VideoSource>(std::unique_ptr<video::VideoSource>)>;
  ParamsStream(const std::string& path, const ParamsOptions& options,
               tracking::FaceTracker& tracker, const SourceWrapper& wrap = {});
  // Any source (a camera: live --camera), called `name` in messages and the metadata. Here
  // options.model may be null: frames are then handed over unfitted (success false, with the
  // tracked landmarks and has_landmarks where a face was found) until SetModel gives one.
  ParamsStream(const video::SourceOptions& source, std::string name, const ParamsOptions& options,
               tracking::FaceTracker& tracker, const SourceWrapper& wrap = {});
  ~ParamsStream();
  ParamsStream(const ParamsStream&) = delete;
  ParamsStream& operator=(const ParamsStream&) = delete;

  // The video's size, frame rate and (when the container says) frame count.
  const video::StreamInfo& Info() const;

  // Tracks, fits and hands over each frame until the video ends or `on_params` returns false.
  // Call once. Nothing accumulates: a camera can run for hours.
  StreamSummary Run(const ParamsCallback& on_params);

  // The model the next frames are fitted with (not owned; it must outlive its use): live's
  // online calibration. May be called from Run's callback.
  void SetModel(const articulatory::ArticulatoryModel* model) { options_.model = model; }

  // What a params table's sidecar records of the stream's parameters, after Run().
  articulatory::ParamsMetadata Metadata(const StreamSummary& summary) const;

 private:
  std::string path_;
  ParamsOptions options_;
  tracking::FaceTracker* tracker_;
  std::unique_ptr<video::VideoSource> source_;
};

}  // namespace avp::pipeline
