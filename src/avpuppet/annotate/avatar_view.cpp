#include "avpuppet/annotate/avatar_view.h"

#include <cmath>
#include <future>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "avpuppet/puppet/avatar_scene.h"
#include "avpuppet/video/image_io.h"

namespace avp::annotate {
namespace {

using appearance::Region;

// Jaw opening of the mouth view, degrees: enough to see between the teeth in the x-ray, little
// enough that the tongue sits as in most speech frames.
constexpr double kMouthViewJawDeg = 8.0;
constexpr float kMouthViewTeethOpacity = 0.35f;

// Framing, head frame in mm (avatar/head.cpp's anatomy): the eyes' centres are at y = 30,
// z = 66.5, 32 mm either side of the midline; the tongue lies between z = 36 (root) and 75
// (tip) around y = -36, the lips at z ~ 90.
constexpr render::Vec3 kEyesCentre = {0.0f, 29.0f, 66.5f};
constexpr float kEyesSpanMm = 120.0f;  // image width at the eyes: both eyes and the brows
constexpr render::Vec3 kMouthCentre = {0.0f, -36.0f, 62.0f};
constexpr float kMouthSpanMm = 90.0f;  // image width at the midline: lips to the tongue root
constexpr float kCameraDistanceMm = 640.0f;

// A camera kCameraDistanceMm from `centre` along `direction` (unit) whose image is `span` mm
// wide there.
render::Camera Framing(const render::Vec3& centre, const render::Vec3& direction, float span,
                       int width, int height) {
  render::Camera camera;
  for (int k = 0; k < 3; ++k) camera.eye[k] = centre[k] + kCameraDistanceMm * direction[k];
  camera.target = centre;
  const float half_height = 0.5f * span * static_cast<float>(height) / static_cast<float>(width);
  camera.fov_y_deg = static_cast<float>(2.0 * std::atan(half_height / kCameraDistanceMm) * 180.0 /
                                        std::numbers::pi);
  camera.near_plane = 300.0f;
  camera.far_plane = 1000.0f;
  return camera;
}

}  // namespace

avatar::AvatarControls AvatarViewControls(const AvatarView& view) {
  avatar::AvatarControls c;
  if (view.region == Region::kMouth) {
    c.jaw_deg = kMouthViewJawDeg;
    c.tongue = Tongue::Of(0.0, view.tongue);
  } else {
    // Both lids: the crop shows one eye, and a face with one lid closed would look odd to match.
    c.eyelid = {view.eyelid, view.eyelid};
  }
  return c;
}

render::Scene AvatarViewScene(const avatar::HeadMeshes& meshes, const AvatarView& view, int width,
                              int height) {
  const bool mouth = view.region == Region::kMouth;
  puppet::SceneOptions options;
  options.view = mouth ? puppet::View::kSideTranslucent : puppet::View::kFront;
  render::Scene scene = puppet::AvatarScene(meshes, {}, options, width, height);
  // The puppet's cameras frame the whole head; zoom in on the part being labelled. The side
  // view looks from the avatar's right, as puppet's does.
  scene.camera = mouth ? Framing(kMouthCentre, {-1.0f, 0.0f, 0.0f}, kMouthSpanMm, width, height)
                       : Framing(kEyesCentre, {0.0f, 0.0f, 1.0f}, kEyesSpanMm, width, height);
  // Seen from the side, the teeth cover the tongue's blade and tip, the part TTV and TTH move:
  // let it show through them.
  if (mouth)
    for (render::DrawItem& item : scene.items)
      if (item.mesh == &meshes.teeth) item.opacity = kMouthViewTeethOpacity;
  return scene;
}

std::string EncodePng(const Image& image) {
  try {
    return video::EncodePng(image);
  } catch (const std::runtime_error&) {
    throw std::runtime_error("cannot encode the avatar image as PNG");
  }
}

AvatarViewRenderer::AvatarViewRenderer(std::string backend)
    : backend_(std::move(backend)), thread_([this] { Loop(); }) {}

AvatarViewRenderer::~AvatarViewRenderer() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

Image AvatarViewRenderer::Render(const AvatarView& view) {
  std::packaged_task<Image()> task([this, view] { return RenderOnThread(view); });
  std::future<Image> result = task.get_future();
  {
    std::lock_guard lock(mutex_);
    if (stopping_) throw std::runtime_error("the avatar renderer is shutting down");
    // std::function needs a copyable callable; the task lives in a shared_ptr.
    tasks_.emplace_back(
        [shared = std::make_shared<std::packaged_task<Image()>>(std::move(task))] { (*shared)(); });
  }
  wake_.notify_one();
  return result.get();
}

void AvatarViewRenderer::Loop() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !tasks_.empty(); });
      if (tasks_.empty()) break;  // stopping, and nothing left to do
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task();
  }
  // The GL context goes on the thread that used it.
  renderer_.reset();
  head_.reset();
}

Image AvatarViewRenderer::RenderOnThread(const AvatarView& view) {
  if (!renderer_) {
    render::RendererOptions options;
    options.width = kAvatarViewWidth;
    options.height = kAvatarViewHeight;
    options.backend = backend_;
    renderer_ = render::Renderer::Create(options);
  }
  if (!head_) head_ = std::make_unique<avatar::Head>();
  const avatar::HeadMeshes& meshes = head_->Pose(AvatarViewControls(view));
  return renderer_->Render(AvatarViewScene(meshes, view, kAvatarViewWidth, kAvatarViewHeight));
}

}  // namespace avp::annotate
