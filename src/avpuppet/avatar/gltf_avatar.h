// A glTF 2.0 / GLB / VRM avatar (gltf/avatar_asset.h) driven by the avatar-independent FaceState
// (core/face_state.h), posed into meshes the renderer draws.
//
// Expression: each of the 52 ARKit blendshapes drives the asset's morph targets of that name,
// matched case-insensitively in ARKit's spelling ("eyeBlinkLeft") or ICT's ("eyeBlink_L"); a
// name with no side ("browInnerUp", "cheekPuff") drives both of the split targets when only those
// exist. A VRM without ARKit targets falls back to its expression presets (jawOpen -> aa,
// mouthFunnel / mouthPucker -> ou, eyeBlinkLeft -> blinkLeft or blink, mouthSmile* -> happy,
// ...). missing_warning() names what the avatar cannot show.
//
// Gaze rotates the eyeballs of assets that have them (ICT's `eyeballs` extras) about their
// centres, and drives the eyeLook* targets (lids) as well; without eyeballs, the eyeLook* targets
// alone. Head motion is not in the meshes: HeadModelMatrix gives the item transform (rotation
// about the neck pivot, translation converted from millimetres to the asset's units).
//
// Tongue: where a primitive's name or material names a tongue (ICT's "Gums and tongue"), the
// tongue is that primitive's texture island (mesh_topology.h: the triangles connected through
// shared vertex indices) that the jaw carries (jawOpen moves every vertex of it) and that reaches
// furthest back (its root lies deeper in the mouth than the lower gums' or the floor's); a
// primitive of one island is the tongue whole. It is rigged with Badin's five parameters
// (FaceState::tongue, each clamped to +-3), as the built-in head's (avatar/head.cpp), along its
// length s (0 at the root, 1 at the tip, the asset's +Z): TB moves the body forward, 3.5 mm per
// unit at the middle and half that at root and tip; TD raises the dorsum, 3 mm per unit at the
// middle, fading to the ends (sin^2); TTV raises and TTH advances the tip, 3 mm per unit at the
// tip, the blade following (((s - 0.5) / 0.5)^2 from s = 0.5). The jaw target carries it as it
// carries the lower teeth; JH sets the share of that movement the tongue follows, 0.9 + 0.1 JH,
// between 0.8 and 1 (never below the floor of the mouth, which follows the jaw whole). All of it
// fades to nothing over 10 mm towards the island's rim, where the tongue joins the floor, so the
// surface stays closed. Each vertex then moves only as far along its displacement as it stays in
// the mouth, sliding along what stops it: in a 1 mm voxel grid of the rest pose, every other
// opaque surface is a wall with a one-cell margin (entered only by vertices that start in it),
// and so is everything in front of the front teeth's inner outline seen from above (within 60
// degrees of straight ahead, or of the rest tongue where the asset tucks its tip under the
// lower incisors); the cells the tongue lies in at rest are its own. The jaw's part of the
// movement is the frame of that grid: the lower jaw moves with the tongue, the palate and upper
// teeth only away from it. Normals follow the displacement.
//
// Frames: the meshes are in the asset's world frame (glTF: metres, +Y up, facing +Z, the
// subject's left at +X), node transforms applied. Not thread safe; one per thread.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/avatar/face_paint.h"
#include "avpuppet/avatar/mouth_shade.h"
#include "avpuppet/core/face_state.h"
#include "avpuppet/gltf/avatar_asset.h"
#include "avpuppet/gltf/morph.h"
#include "avpuppet/render/renderer.h"

namespace avp::avatar {

struct GltfAvatarOptions {
  // Draw primitives marked extras.optional (ICT's cornea, tear films, eye blend and occlusion).
  bool draw_optional = true;
  // Gaze angle (radians) at which an eyeLook* target reaches weight 1.
  double eye_look_full_rad = 0.52;  // 30 degrees
  // Lips and brows painted from the landmarks (face_paint.h) on a landmarked face that has no
  // vertex colours or base-colour texture of its own (the ICT face).
  bool paint_face = true;
  FacePaintOptions face_paint;
  // What lies in the mouth (the parts of the opening the lips bound: socket, gums and tongue,
  // teeth) darkened by its depth behind the lips as posed (mouth_shade.h), as light reaches a
  // real mouth; Pose(state, false) leaves it lit (the x-ray view, which shows the tongue).
  bool shade_mouth = true;
  MouthShadeOptions mouth_shade;
};

// One primitive as the renderer draws it.
struct GltfPart {
  int primitive = -1;  // index into AvatarAsset::primitives
  render::Mesh mesh;   // posed, in the asset's world frame
  render::Material material;
  render::BlendMode blend = render::BlendMode::kAuto;
  float alpha_cutoff = 0.0f;  // glTF MASK
  bool cull_back_faces = false;
  bool skin = false;  // drawn translucent in the x-ray view
  // Index into GltfAvatar::openings() when the part can only be seen through that opening while
  // the skin is opaque (a socket and what lies inside it); else -1.
  int opening = -1;
};

// A hole of the skin into a cavity: the rim of a socket, a primitive whose open edges all lie on
// the skin (ICT's mouth socket, deep in the lips, and eye sockets, behind the lids). While the
// skin is opaque, the socket and the parts lying in its cavity (teeth, gums and tongue; an
// eyeball) show only across the rim, or where they reach out of the cavity in front of it (the
// front teeth between the lips, the front of an eyeball): in the image, within the box of the
// outline's vertices as posed. A scene may limit those parts to that box (GltfAvatarScene does).
// Found at load from the rest pose; expressions are assumed to keep what is inside inside.
struct GltfOpening {
  struct PartVertex {
    std::uint32_t part = 0;    // index into GltfAvatar::parts()
    std::uint32_t vertex = 0;  // into that part's mesh
  };
  std::vector<PartVertex> outline;  // the rim, then the parts' vertices in front of it
  // Seen from the front, the lips' inner edge bounds it tighter, where the avatar's landmarks give
  // it (iBUG 60-67, the mouth's opening only): the front teeth show only between the lips.
  std::vector<PartVertex> aperture;
};

// The tongue's vertices, where the avatar has a rigged tongue (see above).
struct GltfTongue {
  std::size_t part = 0;                 // index into GltfAvatar::parts()
  std::vector<std::uint32_t> vertices;  // of that part's mesh, ascending
  std::vector<std::uint32_t> rim;       // those on the island's rim, where it joins the floor
};

// The axis-aligned box of points, asset units.
struct Box {
  gltf::Vec3 min, max;
};

class GltfAvatar {
 public:
  // Loads the file (gltf::LoadAvatarAsset). Throws std::runtime_error naming the file.
  static std::unique_ptr<GltfAvatar> Load(const std::filesystem::path& path,
                                          const GltfAvatarOptions& options = {});
  GltfAvatar(gltf::AvatarAsset asset, const GltfAvatarOptions& options = {});
  // The asset shared, not copied (it is never changed).
  GltfAvatar(std::shared_ptr<const gltf::AvatarAsset> asset, const GltfAvatarOptions& options = {});
  GltfAvatar(const GltfAvatar&) = delete;
  GltfAvatar& operator=(const GltfAvatar&) = delete;
  // A new avatar at rest with what the constructor derives (openings, tongue rig, paint, pivot,
  // landmarks) copied from this one and the asset shared: what a render thread makes from the
  // avatar loaded once, in a few milliseconds instead of the constructor's 100 or more.
  std::unique_ptr<GltfAvatar> Clone() const;

  // Morphs and poses every drawn part for `state` (head motion aside). Valid until next call.
  // `shade_mouth`: the mouth's inside darkened as options' shade_mouth says; false: lit as the
  // face.
  const std::vector<GltfPart>& Pose(const FaceState& state, bool shade_mouth = true);
  const std::vector<GltfPart>& parts() const { return parts_; }
  const std::vector<GltfOpening>& openings() const { return openings_; }
  // The rigged tongue; nullopt when the avatar has none.
  const std::optional<GltfTongue>& tongue() const { return tongue_; }

  // world_from_model of every part for `motion`, with the built-in head's sign conventions
  // (avatar::HeadModelMatrix): rotation about neck_pivot(), translation in mm scaled to the
  // asset's units.
  render::Mat4 HeadModelMatrix(const HeadMotion& motion) const;

  // The rotation pivot, asset world frame: the VRM head bone; else, for a face with landmarks,
  // a point near the top of the neck (occipital condyles), in the midsagittal plane, 10 % of the
  // nose-to-chin height below the nose tip, 1.25 inter-pupil distances behind the eyes (ICT:
  // about 2.8 cm below and on the plane of the ear canals); else the box's centre at 30 % of
  // its height from the bottom.
  const gltf::Vec3& neck_pivot() const { return neck_pivot_; }
  // Asset units per millimetre: 0.001 (glTF is in metres).
  double units_per_mm() const { return 0.001; }
  // The rest (neutral) box of every drawn part; and of the face (landmarks, or everything).
  const Box& rest_bounds() const { return rest_bounds_; }
  // Landmark `id` (0..67, iBUG) as last posed, asset world frame; nullopt without landmarks.
  std::optional<gltf::Vec3> Landmark(int id) const;
  // The same in the neutral pose (what framing uses, so that expressions do not move the camera).
  std::optional<gltf::Vec3> RestLandmark(int id) const;
  bool has_landmarks() const { return !asset_->landmarks68.empty(); }
  // Target weights of the last Pose (one per AvatarAsset::targets).
  const std::vector<float>& weights() const { return weights_; }
  // "<file>: no targets for N of 52 ARKit blendshapes: a, b, ..." or empty.
  const std::string& missing_warning() const { return missing_warning_; }
  const gltf::AvatarAsset& asset() const { return *asset_; }
  const std::shared_ptr<const gltf::AvatarAsset>& shared_asset() const { return asset_; }

 private:
  struct Drive {  // one asset target (or expression bind) a blendshape drives
    int target = -1;
    float weight = 1.0f;
  };
  void MapBlendshapes();
  void ComputePivot();
  void PaintLipsAndBrows();
  void FindOpenings();
  void RigTongue();
  void PoseTongue(const Tongue& tongue);
  void ShadeMouth(bool shade);
  void WriteVertices(std::size_t part_index, const std::array<float, 9>* eye_rotation,
                     const gltf::Vec3& eye_centre);

  struct CloneTag {};
  GltfAvatar(const GltfAvatar& prototype, CloneTag);

  std::shared_ptr<const gltf::AvatarAsset> asset_;  // never null
  GltfAvatarOptions options_;
  gltf::Morpher morpher_;
  std::array<std::vector<Drive>, kBlendshapeCount> drives_;
  std::vector<float> weights_;
  std::vector<GltfPart> parts_;
  std::vector<GltfOpening> openings_;
  // The mouth's parts (those of the opening with an aperture) and their vertices' own colours.
  struct MouthPart {
    std::size_t part = 0;
    std::vector<std::array<float, 3>> color;
  };
  std::vector<MouthPart> mouth_parts_;
  std::optional<GltfTongue> tongue_;
  struct TongueRig;  // gltf_avatar.cpp
  std::shared_ptr<const TongueRig> tongue_rig_;
  std::vector<int> eye_of_primitive_;  // -1 none, 0 left, 1 right
  gltf::Vec3 neck_pivot_;
  Box rest_bounds_;
  std::vector<gltf::Vec3> rest_landmarks_;  // by id; empty without landmarks
  std::string missing_warning_;
};

}  // namespace avp::avatar
