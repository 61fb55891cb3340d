#include "avpuppet/puppet/gltf_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

namespace avp::puppet {
namespace {

// The image box (with a margin for antialiasing) of an opening's outline as posed, or nullopt when
// a rim point is not in front of the camera.
std::optional<render::PixelRect> OutlineBox(
    const avatar::GltfAvatar& avatar, const std::vector<avatar::GltfOpening::PartVertex>& outline,
    int margin, double vertical_share, const render::Mat4& model, const render::Camera& camera,
    int width, int height) {
  const render::Vec3 view = {camera.target[0] - camera.eye[0], camera.target[1] - camera.eye[1],
                             camera.target[2] - camera.eye[2]};
  const float view_length = std::hypot(view[0], view[1], view[2]);
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (const avatar::GltfOpening::PartVertex& pv : outline) {
    const float* q = avatar.parts()[pv.part].mesh.vertices[pv.vertex].position;
    const render::Vec3 w = {model[0] * q[0] + model[4] * q[1] + model[8] * q[2] + model[12],
                            model[1] * q[0] + model[5] * q[1] + model[9] * q[2] + model[13],
                            model[2] * q[0] + model[6] * q[1] + model[10] * q[2] + model[14]};
    const float depth = ((w[0] - camera.eye[0]) * view[0] + (w[1] - camera.eye[1]) * view[1] +
                         (w[2] - camera.eye[2]) * view[2]) /
                        view_length;
    if (!(depth > camera.near_plane)) return std::nullopt;
    const Point2 p = render::ProjectToImage(camera, width, height, w);
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  if (outline.empty()) return std::nullopt;
  const int extra = static_cast<int>(std::ceil(vertical_share * (y1 - y0)));
  const int left = static_cast<int>(std::floor(x0)) - margin;
  const int top = static_cast<int>(std::floor(y0)) - margin - extra;
  const int right = static_cast<int>(std::ceil(x1)) + margin;
  const int bottom = static_cast<int>(std::ceil(y1)) + margin + extra;
  return render::PixelRect{left, top, right - left + 1, bottom - top + 1};
}

}  // namespace

render::Scene GltfAvatarScene(const avatar::GltfAvatar& avatar, const HeadMotion& motion,
                              const SceneOptions& options, int width, int height) {
  render::Scene scene;
  scene.background = options.background;
  const render::Mat4 model = avatar.HeadModelMatrix(motion);
  const bool xray = options.view == View::kSideTranslucent;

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
  if (options.camera) scene.camera = *options.camera;
  scene.light = ViewLight(options.view);

  // With the skin opaque, what lies in a socket shows only within its opening's outline: the
  // rasteriser drops those parts' other triangles (a third of the ICT head's) unshaded.
  std::vector<std::optional<render::PixelRect>> outline_boxes;
  if (!xray) {
    for (const avatar::GltfOpening& opening : avatar.openings()) {
      // Pixel centres are at integers: a triangle edge through an outline vertex covers samples up
      // to half a pixel beyond it (two pixels of margin). The lips' edge runs between its eight
      // landmarks, curving a little beyond their box (four); as the mouth opens, the lips' edge
      // curls out beyond the landmark vertices (ICT's upper lip raised over the upper teeth rises
      // about half the opening above them), so the box grows by 0.6 of its height up and down.
      const bool aperture = options.view == View::kFront && !opening.aperture.empty();
      outline_boxes.push_back(OutlineBox(avatar, aperture ? opening.aperture : opening.outline,
                                         aperture ? 4 : 2, aperture ? 0.6 : 0.0, model,
                                         scene.camera, width, height));
    }
  }
  // The mouth's opening: the one the rigged tongue (else the teeth, else none) is seen through.
  int mouth_opening = -1;
  if (avatar.tongue()) mouth_opening = avatar.parts()[avatar.tongue()->part].opening;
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
    if (part.opening >= 0 && !outline_boxes.empty()) {
      item.scissor = outline_boxes[static_cast<std::size_t>(part.opening)];
    }
    // The x-ray view cuts the mouth open along the midsagittal plane (1.5 mm on the camera's
    // side of it) so that the tongue shows against the palate and the front teeth, not behind
    // the near gums and molars: the mouth socket and what lies in it, drawn two-sided.
    if (xray && mouth_opening >= 0 && part.opening == mouth_opening) {
      const float keep_from = avatar.neck_pivot().x - 0.0015f;
      item.clip_plane = std::array<float, 4>{1.0f, 0.0f, 0.0f, -keep_from};
      item.cull_back_faces = false;
    }
    scene.items.push_back(item);
  }
  return scene;
}

}  // namespace avp::puppet
