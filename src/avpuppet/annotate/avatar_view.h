// The avatar as the annotation page shows it beside a crop: for an eye item, a front view
// framed on the eyes with both lids at the label's closure; for a mouth item, the x-ray side
// view (translucent skin, View::kSideTranslucent) framed on the mouth, the jaw slightly open so
// the tongue's shape reads clearly. The annotator moves the avatar until it matches the crop.
#pragma once

#include <array>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "avpuppet/appearance/features.h"
#include "avpuppet/avatar/head.h"
#include "avpuppet/core/types.h"
#include "avpuppet/render/renderer.h"

namespace avp::annotate {

// What to show. Eye regions use `eyelid`, the mouth uses `tongue`; the other is ignored.
struct AvatarView {
  appearance::Region region = appearance::Region::kEyeLeft;
  double eyelid = 0.0;  // both lids: 0 open (at rest) .. 1 closed
  TongueShape tongue;   // Badin's units, about -3..3
};

// Image size of every view, pixels (3:2, both framings fit it).
inline constexpr int kAvatarViewWidth = 384;
inline constexpr int kAvatarViewHeight = 256;

// The avatar's pose for a view. JH stays 0: the tongue follows the jaw (the page sets no JH).
avatar::AvatarControls AvatarViewControls(const AvatarView& view);

// The scene for a view of `meshes` (posed with AvatarViewControls(view)), which must outlive it.
render::Scene AvatarViewScene(const avatar::HeadMeshes& meshes, const AvatarView& view, int width,
                              int height);

// PNG bytes of a BGR or grey image. Throws std::runtime_error if encoding fails.
std::string EncodePng(const Image& image);

// Renders views on one dedicated thread, in request order. An OpenGL context is used from one
// thread at a time, and the Head's posed meshes are shared state, so every render of the
// server goes through this queue; the renderer and the head are created on that thread at the
// first request (a server that is never asked for an avatar starts no GL context).
//
// Thread safety: Render() may be called from any number of threads at once.
class AvatarViewRenderer {
 public:
  // `backend` as render::RendererOptions::backend: "auto", "egl" or "osmesa".
  explicit AvatarViewRenderer(std::string backend);
  // Finishes queued renders, then stops the thread (which destroys the renderer).
  ~AvatarViewRenderer();
  AvatarViewRenderer(const AvatarViewRenderer&) = delete;
  AvatarViewRenderer& operator=(const AvatarViewRenderer&) = delete;

  // The view as a kAvatarViewWidth x kAvatarViewHeight BGR image; blocks until rendered.
  // Throws what creating the renderer or rendering throws (std::runtime_error), e.g. when no
  // OpenGL backend is available; a later call tries again.
  Image Render(const AvatarView& view);

 private:
  void Loop();
  Image RenderOnThread(const AvatarView& view);

  const std::string backend_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  // Used on the render thread only.
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<avatar::Head> head_;
  std::thread thread_;  // last: starts once everything it uses exists
};

}  // namespace avp::annotate
