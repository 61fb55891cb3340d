// An avatar as loaded from a glTF 2.0 / GLB / VRM file, independent of any renderer and of any
// particular avatar: triangle primitives in their mesh's space with the node transform that
// places them in the scene, their materials and decoded base-colour textures, morph targets
// stored per primitive as lists of the vertices they move (so a morph costs in proportion to what
// moves, see morph.h), VRM expressions bound to those targets, the head bone, and the optional
// face extras some assets carry (the ICT face's 68 landmark vertices and eyeballs).
//
// Units and axes are the file's (glTF: metres, +Y up, the avatar facing +Z). Built by
// LoadAvatarAsset (gltf_loader.h); immutable afterwards, so it can be shared between threads.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace avp::gltf {

struct Vec2 {
  float x = 0, y = 0;
};
struct Vec3 {
  float x = 0, y = 0, z = 0;
};
struct Vec4 {
  float x = 0, y = 0, z = 0, w = 0;
};

// A 4x4 affine transform, column-major as glTF stores it: m[column * 4 + row].
struct Mat4 {
  std::array<float, 16> m = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

  Mat4 operator*(const Mat4& right) const;
  Vec3 TransformPoint(const Vec3& p) const;
  Vec3 TransformDirection(const Vec3& d) const;  // no translation; not renormalised
  Vec3 Translation() const { return {m[12], m[13], m[14]}; }
};

enum class AlphaMode { kOpaque, kMask, kBlend };

// A decoded image: RGBA, 8 bits per channel, rows from the top (glTF's texture coordinates
// have their origin at the top-left), as stored: sRGB for base-colour textures.
struct TextureImage {
  std::string name;  // the image's name, else its URI, else "image N"
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4
};

// glTF's metallic-roughness material, the parts a renderer of faces uses.
struct Material {
  std::string name;
  Vec4 base_color_factor{1, 1, 1, 1};  // linear RGBA, multiplies the texture and COLOR_0
  float metallic_factor = 1.0f;
  float roughness_factor = 1.0f;
  int base_color_texture = -1;  // index into AvatarAsset::textures; -1 = none
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;  // MASK only: fragments with alpha below it are discarded
  bool double_sided = false;
  bool optional = false;  // extras.optional: a renderer may skip primitives with this material
};

// What one morph target does to one primitive, for the vertices it moves and nothing else.
struct TargetDeltas {
  struct MovedVertex {
    std::uint32_t vertex = 0;
    Vec3 position_delta;  // file units (metres)
    Vec3 normal_delta;    // zero where the file has no NORMAL target
  };
  int target = -1;  // index into AvatarAsset::targets
  // The vertices whose position or normal delta is non-zero, in increasing vertex order; one
  // array of structs so that the morph reads one stream per target.
  std::vector<MovedVertex> moved;
};

// One triangle primitive of one node instance of a mesh.
struct Primitive {
  std::string name;             // primitive.extras.name, else "<mesh name>/<primitive index>"
  int node = -1;                // glTF node index of the instance
  int mesh = -1;                // glTF mesh index
  int mesh_primitive = -1;      // index of the primitive in that glTF mesh
  Mat4 world_from_mesh;         // the node transforms composed from the scene's root
  std::vector<Vec3> positions;  // mesh space
  std::vector<Vec3> normals;    // unit length; computed (smooth) when the file has none
  bool normals_computed = false;
  std::vector<Vec2> texcoords;         // TEXCOORD_0; empty when absent
  std::vector<Vec4> colors;            // COLOR_0 as linear RGBA (A = 1 for VEC3); empty if absent
  std::vector<std::uint32_t> indices;  // triangle list, every index < positions.size()
  int material = -1;                   // index into AvatarAsset::materials; -1 = glTF's default
  bool optional = false;               // extras.optional on the primitive (or its material)
  std::vector<TargetDeltas> morphs;    // only targets that move something here, by target index
};

// A morph target of a glTF mesh. All the primitives of the mesh share it (and all node instances
// of the mesh: one weight drives them all).
struct MorphTarget {
  std::string name;  // mesh.extras.targetNames, else a VRM expression binding it, else "target_N"
  int mesh = -1;     // glTF mesh index
  int index = -1;    // target index within that mesh
  float default_weight = 0.0f;  // mesh.weights
};

// A VRM expression (VRM 1.0's term; VRM 0.x calls it a blend shape group).
struct Expression {
  struct Bind {
    int target = -1;      // index into AvatarAsset::targets
    float weight = 1.0f;  // 0..1 (VRM 0.x's 0..100 divided by 100)
  };
  // VRM 1.0 preset names (aa ih ou ee oh blink blinkLeft blinkRight happy angry sad relaxed
  // surprised lookUp lookDown lookLeft lookRight neutral), VRM 0.x's mapped to them (a -> aa,
  // joy -> happy, blink_l -> blinkLeft, ...); else the custom expression's own name.
  std::string name;
  bool preset = false;
  bool is_binary = false;  // the expression is either off or on (weights above 0.5 round up)
  std::vector<Bind> binds;
};

// The head bone of a humanoid (VRM): a pivot for head rotation.
struct HeadBone {
  int node = -1;
  Mat4 world_from_head;
};

// A vertex standing for one of the 68 iBUG landmarks (mesh.extras.landmarks68).
struct LandmarkVertex {
  int id = -1;         // 0..67, iBUG numbering
  int primitive = -1;  // index into AvatarAsset::primitives
  std::uint32_t vertex = 0;
};

// An eyeball to rotate for gaze (mesh.extras.eyeballs.left/right), in mesh space.
struct Eyeball {
  Vec3 centre;
  Vec3 forward;                 // optical axis, unit length
  std::vector<int> primitives;  // indices into AvatarAsset::primitives that turn with the eye
};

struct AvatarAsset {
  std::filesystem::path source;
  std::vector<Primitive> primitives;   // in scene order (node, then primitive)
  std::vector<Material> materials;     // the file's, by glTF material index
  std::vector<TextureImage> textures;  // the decoded base-colour images
  std::vector<MorphTarget> targets;    // every mesh's targets, mesh by mesh
  std::vector<Expression> expressions;
  std::string vrm_version;  // "0.x", "1.0", or empty when the file is not a VRM
  std::optional<HeadBone> head;
  std::vector<LandmarkVertex> landmarks68;  // empty when the file has none
  std::optional<Eyeball> left_eye;          // the avatar's left (+X for a glTF face)
  std::optional<Eyeball> right_eye;
  std::vector<std::string> warnings;  // one line each: what was skipped or ignored

  // The first target with that name, or -1.
  int FindTarget(std::string_view name) const;
  // The expression with that name, or nullptr.
  const Expression* FindExpression(std::string_view name) const;
  // Vertices whose POSITION delta of `target` is non-zero, over every primitive.
  std::size_t MovedVertexCount(int target) const;
  std::size_t VertexCount() const;
  std::size_t TriangleCount() const;
};

}  // namespace avp::gltf
