// LoadAvatarAsset: a glTF 2.0 file (.gltf with its buffers and images, .glb, or .vrm, which is a
// GLB) into an AvatarAsset. Parsing is tinygltf's; everything it leaves unchecked is checked
// here before it is read (GLB chunk layout, every bufferView and accessor range, sparse indices,
// vertex indices, node and binding references), so a damaged or hostile file gives a
// std::runtime_error with one line "<file>: <problem>", never a crash.
//
// What is read: the default scene's mesh nodes (world transforms composed down the hierarchy),
// their TRIANGLES primitives (strips and fans are converted; points and lines are skipped with
// a warning), POSITION, NORMAL (computed smooth when absent), TEXCOORD_0, COLOR_0, indices;
// pbrMetallicRoughness materials with the base-colour texture decoded to RGBA8; morph targets
// (POSITION and NORMAL deltas, dense or sparse); VRM 0.x and 1.0 expressions and head bone; the
// ICT face's mesh extras (landmarks68, eyeballs). Skins, animations, cameras and other
// attributes are ignored.
#pragma once

#include <filesystem>

#include "avpuppet/gltf/avatar_asset.h"

namespace avp::gltf {

struct LoadOptions {
  // Fail when no morph target moves any vertex of the loaded primitives: an avatar that is to be
  // driven by expressions is useless without them.
  bool require_targets = false;
};

// Loads `path`. Throws std::runtime_error naming the file and the problem.
AvatarAsset LoadAvatarAsset(const std::filesystem::path& path, const LoadOptions& options = {});

}  // namespace avp::gltf
