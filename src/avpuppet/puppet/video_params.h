// The parameter track of a speaker's video, as `avpuppet puppet` makes it before rendering:
// track every frame (reading the appearance maps on the way, if given), calibrate an
// articulatory model on the video itself when none is given, and fit every frame. Shared by
// `puppet` (non-streaming path) and `stimuli`, which also needs the landmarks.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/calibration.h"
#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::puppet {

struct VideoParams {
  articulatory::LandmarkInput input;              // the tracked frames (landmarks), in order
  articulatory::ArticulatoryModel model;          // the given one, or calibrated on the video
  bool calibrated = false;                        // the model was trained on this video
  long long faces = 0;                            // frames with a face
  std::vector<articulatory::ParamsRecord> track;  // one per frame of `input`
  std::string appearance_notice;                  // frames the appearance maps could not read
};

// Throws std::runtime_error for an undecodable video or no face in any frame. `model` and
// `appearance` may be null. `on_frame` also sees every decoded frame and its tracking result.
VideoParams ParamsForVideo(const std::string& path, const tracking::TrackVideoOptions& video,
                           tracking::FaceTracker& tracker,
                           const articulatory::ArticulatoryModel* model,
                           const appearance::AppearanceModel* appearance,
                           const tracking::FrameCallback& on_frame = {});

}  // namespace avp::puppet
