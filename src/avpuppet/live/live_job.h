// avpuppet live as a typed function: a camera (latest_frame_source.h) or a video played at its
// own frame rate (realtime_source.h) -> track + fit (pipeline::ParamsStream) with the speaker's
// model, or one learnt as frames arrive (online_model.h) -> face state (avatar::FaceStateStream,
// the closed-rest rule re-estimated as frames arrive; face_loss.h when the face leaves the
// picture) -> the outputs, frame by frame: VMC bundles and plain OSC to receivers, a Live Link
// Face CSV, the avatar in a window and/or a recording (live_view.h, on a thread of its own). A
// frame that comes while the previous one is still being processed is dropped rather than
// queued, so the outputs stay within a frame of the input.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/generic_prior.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/live/face_loss.h"
#include "avpuppet/live/live_view.h"
#include "avpuppet/live/osc_sender.h"
#include "avpuppet/tracking/face_tracker.h"

namespace avp::live {

struct LiveOptions {
  std::string input;          // a video file, or
  std::optional<int> camera;  // a camera, /dev/videoN
  bool realtime = true;       // a file: false, as fast as it decodes
  // The speaker's model (not owned); null: learnt from the generic prior as frames arrive.
  const articulatory::ArticulatoryModel* model = nullptr;
  articulatory::PriorChoice prior;  // the online calibration's
  std::string save_model;           // write the model learnt online here at the end (atomic)
  avatar::FaceMapping mapping;
  FaceLossOptions face_loss;
  std::optional<OscEndpoint> vmc;  // send VMC bundles here
  std::optional<OscEndpoint> osc;  // send the plain OSC scheme (PlainOscMessages) here
  std::string csv;                 // write a Live Link Face CSV here (atomic); empty: none
  // The avatar drawn in a window and/or recorded (view.window, view.record); neither: no
  // rendering at all. Its fps, audio and speaker size are set from the input. An avatar with a
  // landmark retargeting (AvatarChoice::retarget: the ICT face) is posed through it, as puppet
  // poses it, and then every output (VMC, OSC, CSV) carries those states.
  ViewOptions view;
  std::function<bool()> cancelled;  // polled per frame (Ctrl-C)
  // Called once the input is open and every output ready (the window's error, if any, known).
  std::function<void(const std::string& window_error)> started;
};

// Per frame handed to the tracker, milliseconds from its capture (a camera's read; a file's
// due time), as `bench live` reports them.
struct FrameTimes {
  double face_state_ms = 0.0;  // tracked, fitted and mapped
  double sent_ms = 0.0;        // the VMC / OSC bundles sent and the CSV row written
};

struct LiveResult {
  long long frames = 0;            // handed to the tracker
  long long dropped = 0;           // skipped to keep up with the input's rate
  long long faces = 0;             // of `frames`, with a face
  bool stopped = false;            // cancelled (or the window closed) before the end
  double fps = 0.0;                // the input's
  double seconds = 0.0;            // wall time
  std::vector<FrameTimes> times;   // one per frame (paced inputs: a realtime file, a camera)
  std::vector<double> shown_ms;    // per frame drawn: capture -> presented in the window
                                   // (or rendered, without one)
  long long view_skipped = 0;      // frames the view had no time to draw
  std::vector<double> rss_mb;      // resident memory every 5 s of frames, and at the end
  double median_latency_ms = 0.0;  // of times[].sent_ms
  std::string vmc_report;          // VmcSender::Report, when sending
  std::string osc_report;          // PlainOscSender::Report, when sending
  std::string backend;             // the view's renderer, when drawing
  std::string window_error;        // why there is no window, when one was asked for
  bool recorded = false;           // the recording was completed
  int calibrations = 0;            // models learnt online
  bool model_saved = false;        // save_model written
  long long faces_lost = 0;        // frames shown while the face was away (held or easing)
};

// Throws std::invalid_argument for bad options, std::runtime_error for an input that cannot be
// opened, an output that cannot be written, or a window that cannot open when it is the only
// output. The CSV and the recording are complete or absent:
// a stop (Ctrl-C, Esc in the window) completes them up to it, an error removes them.
LiveResult RunLive(const LiveOptions& options, tracking::FaceTracker& tracker);

}  // namespace avp::live
