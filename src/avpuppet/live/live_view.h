// What `avpuppet live` draws: the avatar posed from each face state, rendered offscreen (EGL or
// OSMesa, as puppet), shown in a window (window.h) and/or recorded to an MP4, on a thread of
// its own so that tracking and the network outputs never wait for the renderer.
//
// The latest frame wins: a frame posted while the previous one is still being drawn replaces
// the one waiting (if any), so what is shown is at most one frame behind. The recording keeps
// the input's timing: a frame that was not drawn is filled with the last one that was.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avpuppet/core/face_state.h"
#include "avpuppet/core/types.h"
#include "avpuppet/puppet/avatar_rig.h"
#include "avpuppet/puppet/avatar_scene.h"

namespace avp::live {

using Clock = std::chrono::steady_clock;

struct ViewOptions {
  puppet::AvatarChoice avatar;  // default: the built-in head
  puppet::SceneOptions scene;
  int width = 640, height = 480;  // the avatar's picture (even sides)
  std::string backend = "auto";   // renderer backend: auto, egl, osmesa
  bool fxaa = true;
  bool window = false;        // show it in a window
  bool side_by_side = false;  // the speaker's frame beside the avatar (window and recording)
  int speaker_width = 0, speaker_height = 0;  // the speaker's frames' size, with side_by_side
  bool show_landmarks = false;   // the tracked landmarks drawn on the speaker (side_by_side)
  std::filesystem::path record;  // an MP4 (or .mov, .mkv) of what is drawn; empty: none
  double fps = 25.0;             // the input's frame rate (the recording's)
  std::filesystem::path audio;   // the recording's sound (a file input); empty: silent
  // Draw every frame posted: Post waits while one is still waiting (a file read as fast as it
  // decodes, where nothing is lost by waiting); otherwise the latest frame wins.
  bool every_frame = false;
};

// One frame to draw.
struct ViewFrame {
  long long index = 0;  // the input's frame index (the recording fills the gaps)
  FaceState state;
  Image speaker;        // BGR, with side_by_side
  TrackRecord tracked;  // the speaker's landmarks, with show_landmarks
  Clock::time_point captured;
};

struct ViewResult {
  long long drawn = 0;                      // frames rendered (and shown, and recorded)
  long long skipped = 0;                    // posted but replaced by a newer frame before drawing
  std::vector<double> capture_to_shown_ms;  // per drawn frame: capture -> presented (window)
                                            // or rendered (no window)
  std::string backend;                      // renderer backend and GL renderer
  std::string window_error;                 // why there is no window, when one was asked for
  bool recorded = false;                    // the recording was committed
  bool quit = false;                        // the window asked to quit (Esc, q, close)
};

class LiveView {
 public:
  // Starts the view thread, which makes the renderer, the avatar, the window and the recording
  // before this returns. Throws std::runtime_error (one line) for a renderer that cannot start
  // or a recording that cannot be written. A window that cannot open is not an error here: the
  // view goes on without it, and window_error() says why.
  explicit LiveView(const ViewOptions& options);
  ~LiveView();  // stops the thread; an uncommitted recording is removed
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  // Hands over a frame to draw; returns at once (with every_frame: once the frame before it is
  // being drawn). Throws what the view thread threw (a renderer or encoder failure), once.
  void Post(ViewFrame frame);
  // True once the window was asked to close.
  bool QuitRequested() const;
  const std::string& window_error() const;

  // Draws what is waiting, stops the thread, and with `commit` completes the recording
  // (otherwise removes it). Call once.
  ViewResult Finish(bool commit);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avp::live
