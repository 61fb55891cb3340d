// avpuppet live as a typed function: a video played at its own frame rate (RealtimeSource), as
// a camera would deliver it, -> track + fit (pipeline::ParamsStream) -> face state
// (avatar::FaceStateStream, the closed-rest rule re-estimated as frames arrive) -> the outputs,
// frame by frame: VMC bundles to a receiver, a Live Link Face CSV. A frame that comes while the
// previous one is still being processed is dropped rather than queued, so the outputs stay
// within a frame of the input.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/live/osc_sender.h"
#include "avpuppet/tracking/face_tracker.h"

namespace avp::live {

struct LiveOptions {
  std::string input;                                       // a video file
  bool realtime = true;                                    // false: as fast as it decodes
  const articulatory::ArticulatoryModel* model = nullptr;  // the speaker's; required
  avatar::FaceMapping mapping;
  std::optional<OscEndpoint> vmc;   // send VMC bundles here
  std::optional<OscEndpoint> osc;   // send the plain OSC scheme (PlainOscMessages) here
  std::string csv;                  // write a Live Link Face CSV here (atomic); empty: none
  std::function<bool()> cancelled;  // polled per frame (Ctrl-C)
};

struct LiveResult {
  long long frames = 0;            // handed to the tracker
  long long dropped = 0;           // skipped to keep up with the input's rate
  long long faces = 0;             // of `frames`, with a face
  bool stopped = false;            // cancelled before the end
  double fps = 0.0;                // the input's
  double seconds = 0.0;            // wall time
  double median_latency_ms = 0.0;  // a frame's due time -> its outputs sent / written
  std::string vmc_report;          // VmcSender::Report, when sending
  std::string osc_report;          // PlainOscSender::Report, when sending
};

// Throws std::invalid_argument for bad options, std::runtime_error for an input that cannot be
// opened or an output that cannot be written; with `csv`, the file is complete or absent (a stop
// commits what was written: every frame up to it).
LiveResult RunLive(const LiveOptions& options, tracking::FaceTracker& tracker);

}  // namespace avp::live
