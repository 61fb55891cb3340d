#include "avpuppet/puppet/avatar_rig.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/avatar/head.h"
#include "avpuppet/avatar/likeness.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/gltf/gltf_loader.h"
#include "avpuppet/gltf/identity.h"
#include "avpuppet/puppet/gltf_scene.h"
#include "avpuppet/tracking/track_video.h"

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
  explicit GltfRig(std::unique_ptr<avatar::GltfAvatar> avatar) : avatar_(std::move(avatar)) {}
  render::Scene Pose(const FaceState& state, const SceneOptions& options, int width,
                     int height) override {
    // The x-ray view shows the tongue through the skin: the mouth lit as the face.
    avatar_->Pose(state, options.view != View::kSideTranslucent);
    return GltfAvatarScene(*avatar_, state.head, options, width, height);
  }
  std::optional<std::pair<render::Vec3, render::Vec3>> RestOuterEyeCorners() const override {
    const std::optional<gltf::Vec3> right = avatar_->RestLandmark(36);
    const std::optional<gltf::Vec3> left = avatar_->RestLandmark(45);
    if (!right || !left) return std::nullopt;
    return std::pair<render::Vec3, render::Vec3>{{right->x, right->y, right->z},
                                                 {left->x, left->y, left->z}};
  }

 private:
  std::unique_ptr<avatar::GltfAvatar> avatar_;
};

// The choice for `asset` (loaded from `file`): its notice and landmark basis.
AvatarChoice ChoiceOf(gltf::AvatarAsset asset, const avatar::GltfAvatarOptions& gltf) {
  AvatarChoice choice;
  choice.name = asset.source.filename().string();
  choice.gltf = gltf;
  // What the speaker's face state moves that this avatar cannot show, found once here by posing
  // each mapped blendshape alone: a blendshape that moves no target (or expression) is missing.
  auto made = std::make_shared<avatar::GltfAvatar>(std::move(asset), gltf);
  avatar::GltfAvatar& probe = *made;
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
  choice.asset = probe.shared_asset();
  choice.prototype = std::move(made);
  return choice;
}

AvatarChoice LoadChoice(const fs::path& file, const avatar::GltfAvatarOptions& gltf) {
  return ChoiceOf(gltf::LoadAvatarAsset(file), gltf);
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

std::optional<fs::path> IdentityFileFor(const AvatarChoice& choice) {
  if (choice.builtin() || choice.asset->source.empty()) return std::nullopt;
  const fs::path& source = choice.asset->source;
  fs::path file = source.parent_path() / (source.stem().string() + "-identity.glb");
  if (!fs::is_regular_file(file)) return std::nullopt;
  return file;
}

std::optional<Shape68> TrackedRestLandmarks(const AvatarChoice& choice) {
  render::RendererOptions renderer_options;
  renderer_options.width = 720;
  renderer_options.height = 576;
  const std::unique_ptr<render::Renderer> renderer = render::Renderer::Create(renderer_options);
  const std::unique_ptr<AvatarRig> rig = AvatarRig::Create(choice);
  Frame frame;
  frame.image = renderer->Render(
      rig->Pose(FaceState{}, SceneOptions{}, renderer_options.width, renderer_options.height));
  const TrackRecord record = tracking::CreateFaceTracker({})->Track(frame);
  if (!record.success) return std::nullopt;
  return record.landmarks;
}

AvatarChoice WithLikeness(const AvatarChoice& choice, const Shape68& speaker_rest,
                          std::string* summary) {
  if (choice.builtin())
    throw std::runtime_error(
        "--likeness needs a glTF avatar with identity modes, not the built-in head");
  const std::optional<fs::path> file = IdentityFileFor(choice);
  if (!file)
    throw std::runtime_error("--likeness: " + choice.name + " has no identity modes (" +
                             choice.asset->source.stem().string() + "-identity.glb beside it)");
  const gltf::AvatarAsset identity = gltf::LoadAvatarAsset(*file);
  // Fitted to the vertices as the tracker sees them at rest.
  avatar::LikenessOptions options;
  options.seen_at_rest = TrackedRestLandmarks(choice);
  avatar::LikenessFit fit;
  try {
    fit = avatar::FitLikeness(*choice.asset, identity, speaker_rest, options);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("--likeness: " + std::string(e.what()));
  }
  AvatarChoice shaped =
      ChoiceOf(gltf::WithIdentity(*choice.asset, identity, fit.weights), choice.gltf);
  shaped.notice = choice.notice;
  if (summary) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "likeness: %zu identity modes of %s fitted to the speaker's face (landmarks "
                  "%.1f mm RMS apart at rest, %.1f mm fitted)",
                  fit.weights.size(), file->filename().string().c_str(), fit.rms_before_mm,
                  fit.rms_after_mm);
    *summary = line;
  }
  return shaped;
}

std::unique_ptr<AvatarRig> AvatarRig::Create(const AvatarChoice& choice,
                                             const avatar::BuiltinHeadScale& builtin_scale) {
  if (choice.builtin()) return std::make_unique<BuiltinRig>(builtin_scale);
  if (choice.prototype) return std::make_unique<GltfRig>(choice.prototype->Clone());
  return std::make_unique<GltfRig>(std::make_unique<avatar::GltfAvatar>(choice.asset, choice.gltf));
}

}  // namespace avp::puppet
