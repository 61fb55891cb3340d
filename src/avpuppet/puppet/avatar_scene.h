// The avatar's posed parts arranged for the renderer: the camera for each view, the light, and
// the translucent skin of the side view that shows the tongue (the paper's Figure 7).
#pragma once

#include <optional>
#include <string>

#include "avpuppet/avatar/head.h"
#include "avpuppet/render/renderer.h"

namespace avp::puppet {

enum class View { kFront, kSide, kSideTranslucent };
// "front", "side", "xray" (side with translucent skin). Throws std::invalid_argument.
View ParseView(const std::string& name);

struct SceneOptions {
  View view = View::kFront;
  render::Vec3 background = {0.05f, 0.06f, 0.08f};  // linear RGB
  // Draw with this camera instead of the view's own (framing like the speaker): the scene is
  // built for it, so what is cut to an opening's image box (the mouth's and eyes' insides) is cut
  // where that camera sees the opening.
  std::optional<render::Camera> camera;
};

// The light every avatar is lit with in `view`: from the upper left in front, from behind the
// camera's shoulder in the side views.
render::Light ViewLight(View view);

// A scene drawing `meshes` (which must outlive it) moved by `motion`.
render::Scene AvatarScene(const avatar::HeadMeshes& meshes, const HeadMotion& motion,
                          const SceneOptions& options, int width, int height);

}  // namespace avp::puppet
