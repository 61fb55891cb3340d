#include "avpuppet/puppet/avatar_scene.h"

#include <stdexcept>

namespace avp::puppet {

View ParseView(const std::string& name) {
  if (name == "front") return View::kFront;
  if (name == "side") return View::kSide;
  if (name == "xray") return View::kSideTranslucent;
  throw std::invalid_argument("unknown view '" + name + "' (front, side, xray)");
}

render::Light ViewLight(View view) {
  render::Light light;
  light.direction =
      view == View::kFront ? render::Vec3{-0.35f, 0.45f, 1.0f} : render::Vec3{-1.0f, 0.5f, 0.6f};
  light.ambient = 0.32f;
  light.diffuse = 0.72f;
  light.specular = 0.10f;
  light.shininess = 20.0f;
  return light;
}

render::Scene AvatarScene(const avatar::HeadMeshes& meshes, const HeadMotion& motion,
                          const SceneOptions& options, int width, int height) {
  render::Scene scene;
  scene.background = options.background;
  const render::Mat4 model = avatar::HeadModelMatrix(motion);
  const bool xray = options.view == View::kSideTranslucent;
  const float skin_opacity = xray ? 0.28f : 1.0f;
  // Opaque inner parts first; the skin and lids are the translucent ones in the x-ray view.
  scene.items.push_back({&meshes.tongue, model, 1.0f});
  scene.items.push_back({&meshes.teeth, model, 1.0f});
  // The skin (with its mouth bag), the eyeballs and the neck's outside are closed or seen from
  // one side only: culling their back faces halves llvmpipe's work for the skin.
  scene.items.push_back({&meshes.eyes, model, 1.0f, true});
  scene.items.push_back({&meshes.neck, model, skin_opacity, true});
  scene.items.push_back({&meshes.lids, model, skin_opacity});
  scene.items.push_back({&meshes.brows, model, skin_opacity});
  scene.items.push_back({&meshes.skin, model, skin_opacity, true});

  // The head is about 230 mm tall; frame it with some room for head motion. A narrow field of
  // view at a distance keeps the perspective close to a portrait lens.
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const float fov = aspect >= 1.0f ? 26.0f : 26.0f / aspect;
  scene.camera.fov_y_deg = fov;
  scene.camera.near_plane = 200.0f;
  scene.camera.far_plane = 1400.0f;
  if (options.view == View::kFront) {
    scene.camera.eye = {0.0f, 0.0f, 640.0f};
    scene.camera.target = {0.0f, -4.0f, 0.0f};
  } else {
    // From the avatar's right, so the face looks to the left of the picture, as in the
    // paper's figure.
    scene.camera.eye = {-640.0f, 0.0f, 30.0f};
    scene.camera.target = {0.0f, -4.0f, 30.0f};
  }
  if (options.camera) scene.camera = *options.camera;
  scene.light = ViewLight(options.view);
  return scene;
}

}  // namespace avp::puppet
