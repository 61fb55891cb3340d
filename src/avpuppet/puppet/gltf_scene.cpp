#include "avpuppet/puppet/gltf_scene.h"

#include <algorithm>
#include <cmath>

namespace avp::puppet {

render::Scene GltfAvatarScene(const avatar::GltfAvatar& avatar, const HeadMotion& motion,
                              const SceneOptions& options, int width, int height) {
  render::Scene scene;
  scene.background = options.background;
  const render::Mat4 model = avatar.HeadModelMatrix(motion);
  const bool xray = options.view == View::kSideTranslucent;
  for (const avatar::GltfPart& part : avatar.parts()) {
    render::DrawItem item;
    item.mesh = &part.mesh;
    item.model = model;
    item.material = part.material;
    item.blend = part.blend;
    item.alpha_cutoff = part.alpha_cutoff;
    item.cull_back_faces = part.cull_back_faces;
    if (xray && part.skin) item.opacity = 0.28f;
    // The x-ray view's films over the eyes add nothing seen from the side through the skin.
    if (xray && part.blend == render::BlendMode::kOverlay) continue;
    scene.items.push_back(item);
  }

  // The head from the top of the skull to the chin, with the same room around it as the
  // built-in head's framing (its 230 mm head in a 295 mm tall picture).
  const avatar::Box& box = avatar.rest_bounds();
  const float top = box.max.y;
  float chin = box.min.y;
  if (const auto landmark = avatar.RestLandmark(8)) chin = landmark->y;
  const float head_height = std::max(top - chin, 1e-6f);
  const float picture_height = head_height * 1.3f;
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const float fov = aspect >= 1.0f ? 26.0f : 26.0f / aspect;
  const float distance = 0.5f * picture_height / std::tan(0.5f * fov * 3.14159265f / 180.0f);
  const float centre_x = 0.5f * (box.min.x + box.max.x);
  const float centre_y = 0.5f * (top + chin) - 0.02f * head_height;
  float face_z = box.max.z;
  if (const auto nose = avatar.RestLandmark(30)) face_z = nose->z;
  const float centre_z = 0.5f * (face_z + box.min.z);
  scene.camera.fov_y_deg = fov;
  scene.camera.near_plane = 0.4f * distance;
  scene.camera.far_plane = 2.5f * distance;
  if (options.view == View::kFront) {
    scene.camera.eye = {centre_x, centre_y, centre_z + distance};
    scene.camera.target = {centre_x, centre_y, centre_z};
  } else {
    scene.camera.eye = {centre_x - distance, centre_y, centre_z};
    scene.camera.target = {centre_x, centre_y, centre_z};
  }
  scene.light = ViewLight(options.view);
  return scene;
}

}  // namespace avp::puppet
