// `avpuppet bench live`: the latency and rate of `avpuppet live` as issue 17 sets them, per
// avatar in one process: a clip looped to a minute at 25 fps and scaled to 640x480 (as a
// webcam delivers), played in real time with the speaker's model, into a 640x480 window and to
// a VMC receiver; each frame stamped at capture and at each stage (face state, OSC sent, frame
// presented in the window). The built-in head runs as the baseline beside the avatar asked for.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avpuppet/puppet/avatar_rig.h"
#include "avpuppet/tracking/face_tracker.h"

namespace avp::live {

struct LiveBenchOptions {
  std::filesystem::path clip;
  double seconds = 60.0;          // the clip looped to this long
  int width = 640, height = 480;  // the input's frames, and the window's avatar
  std::vector<puppet::AvatarChoice> avatars;
  tracking::TrackingOptions tracking;
  std::filesystem::path scratch;  // for the looped input (removed)
};

struct LiveBenchRow {
  std::string avatar;
  long long frames = 0;                     // input frames
  long long processed = 0;                  // tracked and sent
  long long dropped = 0;                    // dropped to keep up
  long long drawn = 0;                      // presented in the window
  double state_p50 = 0, state_p95 = 0;      // capture -> face state, ms
  double sent_p50 = 0, sent_p95 = 0;        // capture -> OSC sent
  double shown_p50 = 0, shown_p95 = 0;      // capture -> presented in the window
  double rss_start_mb = 0, rss_end_mb = 0;  // resident memory after 5 s, and at the end
  std::string backend;
};

// Requires a display (DISPLAY or WAYLAND_DISPLAY: xvfb-run gives one): throws
// std::runtime_error otherwise, and for a clip that cannot be read.
std::vector<LiveBenchRow> BenchLive(const LiveBenchOptions& options);

}  // namespace avp::live
