#include "avpuppet/puppet/avatar_rig.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/avatar/head.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/gltf/gltf_loader.h"
#include "avpuppet/puppet/gltf_scene.h"

namespace avp::puppet {
namespace fs = std::filesystem;

namespace {

class BuiltinRig final : public AvatarRig {
 public:
  explicit BuiltinRig(const avatar::BuiltinHeadScale& scale) : scale_(scale) {}
  render::Scene Pose(const FaceState& state, const SceneOptions& options, int width,
                     int height) override {
    const avatar::AvatarControls controls = avatar::BuiltinHeadControls(state, scale_);
    return AvatarScene(head_.Pose(controls), controls.head, options, width, height);
  }
  std::optional<std::pair<render::Vec3, render::Vec3>> RestOuterEyeCorners() const override {
    return avatar::Head::RestOuterEyeCorners();
  }

 private:
  avatar::BuiltinHeadScale scale_;
  avatar::Head head_;
};

class GltfRig final : public AvatarRig {
 public:
  GltfRig(const gltf::AvatarAsset& asset, const avatar::GltfAvatarOptions& options)
      : avatar_(asset, options) {}
  render::Scene Pose(const FaceState& state, const SceneOptions& options, int width,
                     int height) override {
    // The x-ray view shows the tongue through the skin: the mouth lit as the face.
    avatar_.Pose(state, options.view != View::kSideTranslucent);
    return GltfAvatarScene(avatar_, state.head, options, width, height);
  }
  std::optional<std::pair<render::Vec3, render::Vec3>> RestOuterEyeCorners() const override {
    const std::optional<gltf::Vec3> right = avatar_.RestLandmark(36);
    const std::optional<gltf::Vec3> left = avatar_.RestLandmark(45);
    if (!right || !left) return std::nullopt;
    return std::pair<render::Vec3, render::Vec3>{{right->x, right->y, right->z},
                                                 {left->x, left->y, left->z}};
  }

 private:
  avatar::GltfAvatar avatar_;
};

AvatarChoice LoadChoice(const fs::path& file, const avatar::GltfAvatarOptions& gltf) {
  AvatarChoice choice;
  choice.name = file.filename().string();
  choice.gltf = gltf;
  // What the speaker's face state moves that this avatar cannot show, found once here by posing
  // each mapped blendshape alone: a blendshape that moves no target (or expression) is missing.
  avatar::GltfAvatar probe(gltf::LoadAvatarAsset(file), gltf);
  std::string missing;
  int count = 0;
  for (const Blendshape b : avatar::kMappedBlendshapes) {
    FaceState state;
    state[b] = 1.0;
    probe.Pose(state);
    const std::vector<float>& w = probe.weights();
    if (std::none_of(w.begin(), w.end(), [](float x) { return x != 0.0f; })) {
      missing += std::string(missing.empty() ? "" : ", ") + std::string(BlendshapeName(b));
      ++count;
    }
  }
  if (count > 0)
    choice.notice = choice.name + " has no morph targets for " + std::to_string(count) +
                    " of the " + std::to_string(avatar::kMappedBlendshapes.size()) +
                    " blendshapes the speaker drives (" + missing + "): those movements are lost";
  if (std::optional<avatar::AvatarLandmarkBasis> basis =
          avatar::AvatarLandmarkBasis::Measure(probe))
    choice.retarget = std::make_shared<const avatar::LandmarkRetarget>(std::move(*basis));
  choice.asset = std::make_shared<const gltf::AvatarAsset>(probe.asset());
  return choice;
}

}  // namespace

std::optional<fs::path> DefaultAvatarFile() {
  const std::optional<fs::path> data = FindDataDir();
  if (!data) return std::nullopt;
  fs::path file = *data / "avatars" / "ict-face" / "ict-face.glb";
  if (!fs::is_regular_file(file)) return std::nullopt;
  return file;
}

AvatarChoice ChooseAvatar(const std::string& flag, const avatar::GltfAvatarOptions& gltf) {
  if (flag == "builtin") return {};
  if (flag.empty() || flag == "ict") {
    if (const std::optional<fs::path> file = DefaultAvatarFile()) return LoadChoice(*file, gltf);
    if (flag == "ict")
      throw std::runtime_error(
          "--avatar ict: no avatars/ict-face/ict-face.glb in the data folder ($AVP_DATA_DIR, "
          "else ../shared/data)");
    AvatarChoice builtin;
    builtin.notice =
        "the ICT face (avatars/ict-face/ict-face.glb) is not in the data folder ($AVP_DATA_DIR, "
        "else ../shared/data): drawing the built-in head";
    return builtin;
  }
  if (!fs::exists(flag)) throw std::runtime_error("--avatar " + flag + ": no such file");
  return LoadChoice(flag, gltf);
}

std::unique_ptr<AvatarRig> AvatarRig::Create(const AvatarChoice& choice,
                                             const avatar::BuiltinHeadScale& builtin_scale) {
  if (choice.builtin()) return std::make_unique<BuiltinRig>(builtin_scale);
  return std::make_unique<GltfRig>(*choice.asset, choice.gltf);
}

}  // namespace avp::puppet
