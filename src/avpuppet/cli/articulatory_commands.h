// avpuppet params as a typed function: the flags it reads, the helpers that parse them, and the
// job, so that they can be tested without a command line (RegisterParams binds them to one).
#pragma once

#include <optional>
#include <string>

#include "avpuppet/articulatory/head_pose.h"
#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/cli/face_state_files.h"
#include "avpuppet/cli/model_flags.h"
#include "avpuppet/cli/tracking_flags.h"

namespace avp::cli {

struct ParamsFlags {
  std::string input;                   // a video, a landmark CSV or a folder of .pts files
  std::string output;                  // the parameter CSV to write
  ModelFlags model;                    // speaker model or prior; empty: calibrated on the input
  std::string save_model;              // without `model`: where to write the calibrated model
  std::string appearance;              // appearance model file (videos only); empty: none
  std::string landmarks = "observed";  // landmark columns: observed, model, both, none
  std::string image_size;              // WIDTHxHEIGHT of the video a landmark table came from
  double bound = 3.0;                  // each parameter within +-bound SD; 0: unbounded
  double prior = 0.0;                  // weight of a N(0,1) prior on the parameters; 0: none
  double fps = 0.0;                    // resample a video to this frame rate; 0 keeps the source's
  bool quiet = false;                  // no progress or summary on stderr
  bool face_state = false;             // add the face state's columns (ARKit names, gaze)
  std::string mapping;                 // mapping file whose face_state section maps them
  FaceStateFileFlags arkit;            // --arkit-csv, --arkit-jsonl: the face state's files
  TrackingFlags tracking;              // the face tracker for a video
};

// --landmarks NAME. Throws std::invalid_argument naming the flag for anything else.
articulatory::LandmarkColumns ParseLandmarkColumns(const std::string& name);

// --image-size WIDTHxHEIGHT -> that frame size; "" -> nullopt. Throws std::invalid_argument
// naming the flag for a malformed or non-positive size.
std::optional<articulatory::ImageSize> ParseImageSize(const std::string& text);

// The params command: writes f.output (and f.save_model), or nothing on an error (thrown as
// std::invalid_argument for bad flags, std::runtime_error otherwise). Returns the exit code.
int RunParams(const ParamsFlags& f);

}  // namespace avp::cli
