// A window on the screen that shows one picture at a time: what `avpuppet live --window` draws
// the avatar into. SDL2 (Debian's libsdl2) with its software renderer, so the window never
// shares OpenGL state with the offscreen renderer that draws the avatar on the same thread.
//
// Not thread-safe: one thread makes, shows and polls it.
#pragma once

#include <memory>
#include <string>

#include "avpuppet/core/types.h"

namespace avp::live {

class Window {
 public:
  // Opens a window of width x height pixels titled `title` on the display. Throws
  // std::runtime_error (one line: SDL's reason, and that there may be no display) when it
  // cannot.
  Window(const std::string& title, int width, int height);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  // Shows a BGR image, scaled to the window, and returns once it was presented. Throws
  // std::invalid_argument for an image that is not 3-channel.
  void Show(const Image& image);
  // Handles the window's events since the last call; true once the user asked to quit (Esc, q,
  // or the window's close button).
  bool QuitRequested();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avp::live
