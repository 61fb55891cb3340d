// A glTF avatar's posed parts (avatar/gltf_avatar.h) arranged for the renderer, in the same
// front / side / x-ray views as the built-in head (avatar_scene.h), framed from the avatar's own
// rest bounds and landmarks so that an avatar of any size and units fills the picture alike.
#pragma once

#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/puppet/avatar_scene.h"
#include "avpuppet/render/renderer.h"

namespace avp::puppet {

// A scene drawing `avatar`'s current parts (which must outlive it: the next Pose changes them)
// moved by `motion`. Front: from +Z; side and x-ray: from the avatar's right, the face to the
// left of the picture; x-ray: the skin translucent and the mouth (its socket and what lies in
// it) cut open 1.5 mm on the camera's side of the midsagittal plane, so the tongue shows against
// the palate and the front teeth. Front and side views limit the mouth's and eyes' insides to
// their openings' image boxes (GltfOpening).
render::Scene GltfAvatarScene(const avatar::GltfAvatar& avatar, const HeadMotion& motion,
                              const SceneOptions& options, int width, int height);

}  // namespace avp::puppet
