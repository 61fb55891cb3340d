#include "avpuppet/live/window.h"

#include <cstdlib>
#include <mutex>
#include <stdexcept>

#include <SDL.h>

namespace avp::live {
namespace {

// SDL's video subsystem is started once per process and never stopped (SDL_Quit at exit is
// left to the process), so that windows can be opened again.
void InitVideo() {
  static std::mutex mutex;
  static bool initialized = false;
  const std::lock_guard<std::mutex> lock(mutex);
  if (initialized) return;
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");  // Ctrl-C stays ours (cli::Interrupt)
  // The window's pixels go to X directly (XShm), not through an OpenGL texture SDL would make
  // on this thread, where the avatar's offscreen EGL context is current.
  SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");
  // The display the environment names: X (DISPLAY) first, then Wayland; SDL_VIDEODRIVER, when
  // set, chooses. Without any, SDL would fall back to its offscreen driver, a window nobody
  // sees: that is no display.
  const char* driver = std::getenv("SDL_VIDEODRIVER");
  if (!driver || !*driver) {
    const auto set = [](const char* name) {
      const char* value = std::getenv(name);
      return value && *value;
    };
    if (set("DISPLAY"))
      SDL_SetHint(SDL_HINT_VIDEODRIVER, "x11");
    else if (set("WAYLAND_DISPLAY"))
      SDL_SetHint(SDL_HINT_VIDEODRIVER, "wayland");
    else
      throw std::runtime_error(
          "cannot open a window: no display (DISPLAY and WAYLAND_DISPLAY are unset; run under "
          "xvfb-run for a virtual one)");
  }
  if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0)
    throw std::runtime_error(std::string("cannot open a window: ") + SDL_GetError() +
                             " (no display? check DISPLAY, or run under xvfb-run)");
  initialized = true;
}

}  // namespace

struct Window::Impl {
  SDL_Window* window = nullptr;
  SDL_Renderer* renderer = nullptr;
  SDL_Texture* texture = nullptr;
  int texture_width = 0, texture_height = 0;
  bool quit = false;

  ~Impl() {
    if (texture) SDL_DestroyTexture(texture);
    if (renderer) SDL_DestroyRenderer(renderer);
    if (window) SDL_DestroyWindow(window);
  }
};

Window::Window(const std::string& title, int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("a window needs a positive size");
  InitVideo();
  impl_->window = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED,
                                   width, height, SDL_WINDOW_SHOWN);
  if (!impl_->window)
    throw std::runtime_error(std::string("cannot open a window: ") + SDL_GetError() +
                             " (no display? set DISPLAY, or run under xvfb-run)");
  impl_->renderer = SDL_CreateRenderer(impl_->window, -1, SDL_RENDERER_SOFTWARE);
  if (!impl_->renderer)
    throw std::runtime_error(std::string("cannot draw in the window: ") + SDL_GetError());
  SDL_SetHint(SDL_HINT_RENDER_SCALE_QUALITY, "linear");
}

Window::~Window() = default;

void Window::Show(const Image& image) {
  if (image.channels() != 3) throw std::invalid_argument("Window::Show takes a BGR image");
  Impl& w = *impl_;
  if (!w.texture || w.texture_width != image.width() || w.texture_height != image.height()) {
    if (w.texture) SDL_DestroyTexture(w.texture);
    w.texture = SDL_CreateTexture(w.renderer, SDL_PIXELFORMAT_BGR24, SDL_TEXTUREACCESS_STREAMING,
                                  image.width(), image.height());
    if (!w.texture)
      throw std::runtime_error(std::string("cannot draw in the window: ") + SDL_GetError());
    w.texture_width = image.width();
    w.texture_height = image.height();
  }
  SDL_UpdateTexture(w.texture, nullptr, image.data(), static_cast<int>(image.stride()));
  SDL_RenderClear(w.renderer);
  SDL_RenderCopy(w.renderer, w.texture, nullptr, nullptr);
  SDL_RenderPresent(w.renderer);
}

bool Window::QuitRequested() {
  SDL_Event event;
  while (SDL_PollEvent(&event)) {
    if (event.type == SDL_QUIT ||
        (event.type == SDL_WINDOWEVENT && event.window.event == SDL_WINDOWEVENT_CLOSE))
      impl_->quit = true;
    if (event.type == SDL_KEYDOWN &&
        (event.key.keysym.sym == SDLK_ESCAPE || event.key.keysym.sym == SDLK_q))
      impl_->quit = true;
  }
  return impl_->quit;
}

}  // namespace avp::live
