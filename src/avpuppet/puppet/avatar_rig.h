// The avatar a job draws, behind one interface: the built-in head (avatar/head.h, through
// BuiltinHeadControls) or a glTF / VRM avatar (avatar/gltf_avatar.h), both posed from a
// FaceState and arranged in the same front / side / x-ray views.
//
// Which avatar: `--avatar builtin`, `--avatar ict` (the ICT face of the data folder), or a
// glTF / GLB / VRM file; without the flag the ICT face where it is found ($AVP_DATA_DIR, else
// ../shared/data), else the built-in head with a one-line notice.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/core/face_state.h"
#include "avpuppet/core/types.h"
#include "avpuppet/gltf/avatar_asset.h"
#include "avpuppet/puppet/avatar_scene.h"
#include "avpuppet/render/renderer.h"

namespace avp::puppet {

// A loaded avatar, shared by every job (and thread) that draws it: null asset = built-in head.
struct AvatarChoice {
  std::shared_ptr<const gltf::AvatarAsset> asset;
  std::string name = "built-in head";  // for messages: "built-in head", "ict-face.glb", ...
  std::string notice;  // what the user should know (the default absent, targets missing)
  // For a glTF avatar with landmarks: its landmark basis, to retarget the speaker's landmarks
  // onto (avatar/landmark_retarget.h); null otherwise.
  std::shared_ptr<const avatar::LandmarkRetarget> retarget;
  avatar::GltfAvatarOptions gltf;  // how each thread's GltfAvatar is made
  // The avatar made once from `asset` and `gltf` (its openings, tongue rig and paint found at
  // load), which each rig clones (GltfAvatar::Clone); null: each rig makes its own.
  std::shared_ptr<const avatar::GltfAvatar> prototype;
  bool builtin() const { return asset == nullptr; }
};

// The ICT face's file in the data folder, if it is there.
std::optional<std::filesystem::path> DefaultAvatarFile();

// `flag` as the --avatar option takes it: "" (the default), "builtin", "ict" or a file. Loads
// the file. Throws std::runtime_error (one line, naming the file) for a file that is not a usable
// avatar, and for "ict" where the data folder has none.
AvatarChoice ChooseAvatar(const std::string& flag, const avatar::GltfAvatarOptions& gltf = {});

// The identity modes (gltf/identity.h) of a glTF avatar: NAME-identity.glb beside NAME.glb
// (the ICT face's ict-face-identity.glb); nullopt for the built-in head or when there is none.
std::optional<std::filesystem::path> IdentityFileFor(const AvatarChoice& choice);

// The avatar's landmarks as the default tracker (tracking::TrackingOptions{}) finds them on a
// front-view render of it at rest (720x576, pixels); nullopt when it finds no face there.
std::optional<Shape68> TrackedRestLandmarks(const AvatarChoice& choice);

// `choice` with the avatar's identity modes fitted to the speaker's closed rest (head units,
// avatar::SpeakerClosedRest) and baked in (avatar/likeness.h), its landmark basis measured
// again; `summary` (when given) gets one line on what was fitted. Throws std::runtime_error (one
// line) for the built-in head or an avatar without identity modes or landmarks.
AvatarChoice WithLikeness(const AvatarChoice& choice, const Shape68& speaker_rest,
                          std::string* summary = nullptr);

// One avatar posed for one thread (not thread safe).
class AvatarRig {
 public:
  virtual ~AvatarRig() = default;
  // Poses the avatar for `state` and returns the scene that draws it in `options`' view; the
  // scene points into the rig and is valid until the next call.
  virtual render::Scene Pose(const FaceState& state, const SceneOptions& options, int width,
                             int height) = 0;
  // The outer eye corners at rest (landmarks 36, 45: the subject's right, then left) in the
  // scene's world frame, for framing; nullopt for an avatar without landmarks.
  virtual std::optional<std::pair<render::Vec3, render::Vec3>> RestOuterEyeCorners() const = 0;

  static std::unique_ptr<AvatarRig> Create(const AvatarChoice& choice,
                                           const avatar::BuiltinHeadScale& builtin_scale = {});
};

}  // namespace avp::puppet
