#include "avpuppet/avatar/gltf_avatar.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string_view>
#include <utility>

#include "avpuppet/avatar/head.h"
#include "avpuppet/gltf/gltf_loader.h"
#include "avpuppet/gltf/mesh_topology.h"

namespace avp::avatar {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

bool IsIdentity(const gltf::Mat4& m) {
  static const gltf::Mat4 identity;
  return m.m == identity.m;
}

// VRM presets standing in for an ARKit blendshape the avatar has no target for: (preset,
// share of the blendshape's weight), tried in order until one exists.
struct Fallback {
  std::string_view blendshape;
  std::vector<std::pair<std::string_view, float>> presets;  // the first one present is used
};

const std::vector<Fallback>& Fallbacks() {
  static const std::vector<Fallback> table = {
      {"jawOpen", {{"aa", 1.0f}}},
      {"mouthFunnel", {{"ou", 1.0f}}},
      {"mouthPucker", {{"ou", 1.0f}}},
      {"eyeBlinkLeft", {{"blinkLeft", 1.0f}, {"blink", 0.5f}}},
      {"eyeBlinkRight", {{"blinkRight", 1.0f}, {"blink", 0.5f}}},
      {"mouthSmileLeft", {{"happy", 0.5f}}},
      {"mouthSmileRight", {{"happy", 0.5f}}},
      {"mouthStretchLeft", {{"ee", 0.5f}}},
      {"mouthStretchRight", {{"ee", 0.5f}}},
      {"mouthFrownLeft", {{"sad", 0.5f}}},
      {"mouthFrownRight", {{"sad", 0.5f}}},
      {"eyeWideLeft", {{"surprised", 0.5f}}},
      {"eyeWideRight", {{"surprised", 0.5f}}},
      {"eyeLookUpLeft", {{"lookUp", 0.5f}}},
      {"eyeLookUpRight", {{"lookUp", 0.5f}}},
      {"eyeLookDownLeft", {{"lookDown", 0.5f}}},
      {"eyeLookDownRight", {{"lookDown", 0.5f}}},
      // VRM's lookLeft is towards the avatar's left: the left eye looks out, the right one in.
      {"eyeLookOutLeft", {{"lookLeft", 0.5f}}},
      {"eyeLookInRight", {{"lookLeft", 0.5f}}},
      {"eyeLookInLeft", {{"lookRight", 0.5f}}},
      {"eyeLookOutRight", {{"lookRight", 0.5f}}},
  };
  return table;
}

// 3x3 row-major rotation of an eye in the asset frame (facing +Z, left +X, up +Y): yaw about
// +Y (towards +X, the subject's left), then pitch up.
std::array<float, 9> EyeRotation(const Gaze& gaze) {
  const double cy = std::cos(gaze.yaw), sy = std::sin(gaze.yaw);
  const double cp = std::cos(-gaze.pitch), sp = std::sin(-gaze.pitch);
  // Ry(yaw) * Rx(-pitch)
  const double r[9] = {cy, sy * sp, sy * cp, 0, cp, -sp, -sy, cy * sp, cy * cp};
  std::array<float, 9> out{};
  for (int i = 0; i < 9; ++i) out[static_cast<std::size_t>(i)] = static_cast<float>(r[i]);
  return out;
}

gltf::Vec3 Rotate(const std::array<float, 9>& r, const gltf::Vec3& v) {
  return {r[0] * v.x + r[1] * v.y + r[2] * v.z, r[3] * v.x + r[4] * v.y + r[5] * v.z,
          r[6] * v.x + r[7] * v.y + r[8] * v.z};
}

}  // namespace

std::unique_ptr<GltfAvatar> GltfAvatar::Load(const std::filesystem::path& path,
                                             const GltfAvatarOptions& options) {
  return std::make_unique<GltfAvatar>(gltf::LoadAvatarAsset(path), options);
}

GltfAvatar::GltfAvatar(gltf::AvatarAsset asset, const GltfAvatarOptions& options)
    : asset_(std::move(asset)), options_(options), morpher_(asset_) {
  weights_.assign(asset_.targets.size(), 0.0f);
  MapBlendshapes();

  // The skin: the material of the face that carries the landmarks, else of the largest opaque
  // primitive.
  int skin_material = -1;
  if (!asset_.landmarks68.empty()) {
    skin_material =
        asset_.primitives[static_cast<std::size_t>(asset_.landmarks68[0].primitive)].material;
  } else {
    std::size_t most = 0;
    for (const gltf::Primitive& p : asset_.primitives) {
      const bool opaque =
          p.material < 0 || asset_.materials[static_cast<std::size_t>(p.material)].alpha_mode ==
                                gltf::AlphaMode::kOpaque;
      if (opaque && p.indices.size() > most) {
        most = p.indices.size();
        skin_material = p.material;
      }
    }
  }

  eye_of_primitive_.assign(asset_.primitives.size(), -1);
  for (int side = 0; side < 2; ++side) {
    const std::optional<gltf::Eyeball>& eye = side == 0 ? asset_.left_eye : asset_.right_eye;
    if (!eye) continue;
    for (int p : eye->primitives) eye_of_primitive_[static_cast<std::size_t>(p)] = side;
  }

  rest_bounds_.min = {1e30f, 1e30f, 1e30f};
  rest_bounds_.max = {-1e30f, -1e30f, -1e30f};
  for (std::size_t i = 0; i < asset_.primitives.size(); ++i) {
    const gltf::Primitive& p = asset_.primitives[i];
    gltf::Material material;
    material.metallic_factor = 0.0f;  // glTF's default material is metallic; a face is not
    if (p.material >= 0) material = asset_.materials[static_cast<std::size_t>(p.material)];
    if ((p.optional || material.optional) && !options_.draw_optional) continue;
    GltfPart part;
    part.primitive = static_cast<int>(i);
    const gltf::Vec4& c = material.base_color_factor;
    part.material = render::MaterialFromPbr({c.x, c.y, c.z, c.w}, material.roughness_factor,
                                            material.metallic_factor);
    part.blend = material.alpha_mode == gltf::AlphaMode::kBlend ? render::BlendMode::kOverlay
                                                                : render::BlendMode::kAuto;
    if (material.alpha_mode == gltf::AlphaMode::kMask) {
      part.alpha_cutoff = std::max(material.alpha_cutoff, 1e-3f);
    } else if (material.alpha_mode == gltf::AlphaMode::kOpaque) {
      part.material.base_color[3] = 1.0f;  // glTF: alpha is ignored for OPAQUE
    }
    // glTF's single-sided means back faces are culled (as any glTF viewer does).
    part.cull_back_faces = !material.double_sided;
    part.skin = p.material == skin_material && material.alpha_mode == gltf::AlphaMode::kOpaque;
    part.mesh.vertices.resize(p.positions.size());
    for (std::size_t v = 0; v < p.positions.size(); ++v) {
      render::Vertex& vertex = part.mesh.vertices[v];
      if (!p.colors.empty()) {
        const gltf::Vec4& vc = p.colors[v];
        vertex.color[0] = vc.x;
        vertex.color[1] = vc.y;
        vertex.color[2] = vc.z;
        vertex.color[3] = material.alpha_mode == gltf::AlphaMode::kOpaque ? 1.0f : vc.w;
      }
      const gltf::Vec3 w = p.world_from_mesh.TransformPoint(p.positions[v]);
      rest_bounds_.min = {std::min(rest_bounds_.min.x, w.x), std::min(rest_bounds_.min.y, w.y),
                          std::min(rest_bounds_.min.z, w.z)};
      rest_bounds_.max = {std::max(rest_bounds_.max.x, w.x), std::max(rest_bounds_.max.y, w.y),
                          std::max(rest_bounds_.max.z, w.z)};
    }
    part.mesh.indices = p.indices;
    parts_.push_back(std::move(part));
  }
  Pose(FaceState{});
  if (asset_.landmarks68.size() == 68) {
    for (int id = 0; id < 68; ++id) rest_landmarks_.push_back(Landmark(id).value_or(gltf::Vec3{}));
  }
  ComputePivot();
  FindOpenings();
}

void GltfAvatar::FindOpenings() {
  // Rest positions (the constructor posed the neutral face), world frame, compared exactly as the
  // rims a socket shares with the skin are.
  std::vector<std::vector<gltf::Vec3>> positions(parts_.size());
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    positions[i].resize(parts_[i].mesh.vertices.size());
    for (std::size_t v = 0; v < positions[i].size(); ++v) {
      const float* p = parts_[i].mesh.vertices[v].position;
      positions[i][v] = {p[0], p[1], p[2]};
    }
  }
  // The parts as one welded surface, for open rims across parts.
  struct Soup {
    std::vector<gltf::Vec3> positions;
    std::vector<std::uint32_t> indices;
    void Add(const std::vector<gltf::Vec3>& p, const std::vector<std::uint32_t>& idx) {
      const auto base = static_cast<std::uint32_t>(positions.size());
      positions.insert(positions.end(), p.begin(), p.end());
      for (std::uint32_t i : idx) indices.push_back(base + i);
    }
    std::vector<std::array<gltf::Vec3, 3>> Triangles() const {
      std::vector<std::array<gltf::Vec3, 3>> out;
      for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        out.push_back(
            {positions[indices[t]], positions[indices[t + 1]], positions[indices[t + 2]]});
      }
      return out;
    }
  };
  Soup skin;
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    if (parts_[i].skin) skin.Add(positions[i], parts_[i].mesh.indices);
  }
  if (skin.positions.empty()) return;
  const auto on_skin = [&](const std::vector<gltf::Vec3>& points) {
    std::vector<gltf::Vec3> all = skin.positions;
    all.insert(all.end(), points.begin(), points.end());
    const std::vector<std::uint32_t> rep = gltf::PositionRepresentatives(all);
    for (std::size_t k = skin.positions.size(); k < all.size(); ++k) {
      if (rep[k] >= skin.positions.size()) return false;
    }
    return true;
  };
  const auto opaque = [](const GltfPart& part) {
    return part.blend == render::BlendMode::kAuto && part.alpha_cutoff == 0.0f &&
           part.material.base_color[3] >= 1.0f;
  };

  // Sockets, and the cavity each encloses (closed by a fan across its rim).
  std::vector<gltf::ClosedSurface> cavities;
  Soup solid = skin;  // the skin and its sockets: the head's solid, closed but at the neck
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const GltfPart& socket = parts_[i];
    if (socket.skin || !opaque(socket)) continue;
    const std::vector<std::vector<std::uint32_t>> loops =
        gltf::BoundaryLoops(positions[i], socket.mesh.indices);
    if (loops.empty()) continue;
    GltfOpening opening;
    std::vector<gltf::Vec3> rim_points;
    for (const auto& loop : loops) {
      for (std::uint32_t v : loop) {
        opening.outline.push_back({static_cast<std::uint32_t>(i), v});
        rim_points.push_back(positions[i][v]);
      }
    }
    if (!on_skin(rim_points)) continue;
    Soup cavity;
    cavity.Add(positions[i], socket.mesh.indices);
    std::vector<std::array<gltf::Vec3, 3>> closed = cavity.Triangles();
    const std::vector<std::array<gltf::Vec3, 3>> cap =
        gltf::CapLoops(positions[i], socket.mesh.indices);
    closed.insert(closed.end(), cap.begin(), cap.end());
    cavities.emplace_back(std::move(closed));
    solid.Add(positions[i], socket.mesh.indices);
    parts_[i].opening = static_cast<int>(openings_.size());
    openings_.push_back(std::move(opening));
  }
  if (openings_.empty()) return;
  std::vector<std::array<gltf::Vec3, 3>> solid_triangles = solid.Triangles();
  const std::vector<std::array<gltf::Vec3, 3>> neck =
      gltf::CapLoops(solid.positions, solid.indices);
  solid_triangles.insert(solid_triangles.end(), neck.begin(), neck.end());
  const gltf::ClosedSurface head_solid(std::move(solid_triangles));

  // A part belongs to opening k when some of its vertices lie in cavity k and none in another.
  // Its vertices in the open (outside the cavity and the solid: the front teeth between the lips,
  // the front of an eyeball between the lids), with every triangle that reaches them, join the
  // opening's outline: what shows of the part lies in the cavity, seen across the rim, or there.
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    GltfPart& part = parts_[p];
    if (part.skin || part.opening >= 0 || part.mesh.indices.empty()) continue;
    int cavity = -1;
    bool one_cavity = true;
    std::vector<std::int8_t> where(positions[p].size(), -2);  // -2 untested, -1 open, 0 hidden
    for (std::uint32_t v : part.mesh.indices) {
      if (where[v] != -2) continue;
      int in = -1;
      for (std::size_t k = 0; k < cavities.size() && in < 0; ++k) {
        if (cavities[k].Contains(positions[p][v])) in = static_cast<int>(k);
      }
      if (in >= 0) {
        one_cavity = one_cavity && (cavity < 0 || in == cavity);
        cavity = in;
        where[v] = 0;
      } else {
        where[v] = head_solid.Contains(positions[p][v]) ? 0 : -1;
      }
    }
    if (cavity < 0 || !one_cavity) continue;
    part.opening = cavity;
    std::vector<std::uint8_t> outline(positions[p].size(), 0);
    const std::vector<std::uint32_t>& idx = part.mesh.indices;
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
      if (where[idx[t]] == -1 || where[idx[t + 1]] == -1 || where[idx[t + 2]] == -1) {
        outline[idx[t]] = outline[idx[t + 1]] = outline[idx[t + 2]] = 1;
      }
    }
    for (std::size_t v = 0; v < outline.size(); ++v) {
      if (outline[v]) {
        openings_[static_cast<std::size_t>(cavity)].outline.push_back(
            {static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(v)});
      }
    }
  }
}

std::optional<gltf::Vec3> GltfAvatar::RestLandmark(int id) const {
  if (id < 0 || static_cast<std::size_t>(id) >= rest_landmarks_.size()) return std::nullopt;
  return rest_landmarks_[static_cast<std::size_t>(id)];
}

void GltfAvatar::MapBlendshapes() {
  std::map<std::string, std::vector<int>> by_name;  // lower-case name -> targets
  for (std::size_t t = 0; t < asset_.targets.size(); ++t) {
    by_name[Lower(asset_.targets[t].name)].push_back(static_cast<int>(t));
  }
  const auto find = [&](const std::string& name) -> const std::vector<int>* {
    const auto it = by_name.find(Lower(name));
    return it == by_name.end() ? nullptr : &it->second;
  };
  std::vector<std::string> missing;
  for (int b = 0; b < kBlendshapeCount; ++b) {
    const std::string name(kBlendshapeNames[static_cast<std::size_t>(b)]);
    std::vector<std::string> candidates = {name};
    if (EndsWith(name, "Left")) candidates.push_back(name.substr(0, name.size() - 4) + "_L");
    if (EndsWith(name, "Right")) candidates.push_back(name.substr(0, name.size() - 5) + "_R");
    std::vector<Drive>& drives = drives_[static_cast<std::size_t>(b)];
    for (const std::string& candidate : candidates) {
      if (const std::vector<int>* targets = find(candidate)) {
        for (int t : *targets) drives.push_back({t, 1.0f});
        break;
      }
    }
    if (drives.empty() && !EndsWith(name, "Left") && !EndsWith(name, "Right")) {
      // An unsided ARKit name driving the asset's split pair.
      for (const auto& [left, right] :
           {std::pair{name + "_L", name + "_R"}, std::pair{name + "Left", name + "Right"}}) {
        const std::vector<int>* l = find(left);
        const std::vector<int>* r = find(right);
        if (l == nullptr || r == nullptr) continue;
        for (int t : *l) drives.push_back({t, 1.0f});
        for (int t : *r) drives.push_back({t, 1.0f});
        break;
      }
    }
    if (drives.empty()) {
      for (const Fallback& fallback : Fallbacks()) {
        if (fallback.blendshape != name) continue;
        for (const auto& [preset, share] : fallback.presets) {
          const gltf::Expression* expression = asset_.FindExpression(preset);
          if (expression == nullptr || expression->binds.empty()) continue;
          for (const gltf::Expression::Bind& bind : expression->binds) {
            drives.push_back({bind.target, share * bind.weight});
          }
          break;
        }
      }
    }
    if (drives.empty()) missing.push_back(name);
  }
  if (!missing.empty()) {
    missing_warning_ = asset_.source.filename().string() + ": no targets for " +
                       std::to_string(missing.size()) + " of " + std::to_string(kBlendshapeCount) +
                       " ARKit blendshapes: ";
    for (std::size_t i = 0; i < missing.size(); ++i) {
      missing_warning_ += (i == 0 ? "" : ", ") + missing[i];
    }
  }
}

void GltfAvatar::ComputePivot() {
  if (asset_.head) {
    neck_pivot_ = asset_.head->world_from_head.Translation();
    return;
  }
  const auto landmark = [&](int id) { return RestLandmark(id); };
  if (has_landmarks() && landmark(30) && landmark(8) && landmark(36) && landmark(45)) {
    gltf::Vec3 left, right;  // eye centres, world frame
    if (asset_.left_eye && asset_.right_eye && !asset_.left_eye->primitives.empty() &&
        !asset_.right_eye->primitives.empty()) {
      const auto world = [&](const gltf::Eyeball& eye) {
        return asset_.primitives[static_cast<std::size_t>(eye.primitives[0])]
            .world_from_mesh.TransformPoint(eye.centre);
      };
      left = world(*asset_.left_eye);
      right = world(*asset_.right_eye);
    } else {
      const auto mean = [&](int first) {
        gltf::Vec3 sum;
        for (int id = first; id < first + 6; ++id) {
          const gltf::Vec3 p = landmark(id).value_or(gltf::Vec3{});
          sum = {sum.x + p.x / 6, sum.y + p.y / 6, sum.z + p.z / 6};
        }
        return sum;
      };
      right = mean(36);  // iBUG 36-41: the subject's right eye
      left = mean(42);
    }
    const gltf::Vec3 nose = *landmark(30);
    const gltf::Vec3 chin = *landmark(8);
    const float ipd = std::hypot(left.x - right.x, left.y - right.y, left.z - right.z);
    neck_pivot_ = {0.5f * (left.x + right.x), nose.y - 0.1f * (nose.y - chin.y),
                   0.5f * (left.z + right.z) - 1.25f * ipd};
    return;
  }
  const Box& b = rest_bounds_;
  neck_pivot_ = {0.5f * (b.min.x + b.max.x), b.min.y + 0.3f * (b.max.y - b.min.y),
                 0.5f * (b.min.z + b.max.z)};
}

std::optional<gltf::Vec3> GltfAvatar::Landmark(int id) const {
  for (const gltf::LandmarkVertex& l : asset_.landmarks68) {
    if (l.id != id) continue;
    const auto p = static_cast<std::size_t>(l.primitive);
    return asset_.primitives[p].world_from_mesh.TransformPoint(morpher_.positions(p)[l.vertex]);
  }
  return std::nullopt;
}

const std::vector<GltfPart>& GltfAvatar::Pose(const FaceState& state) {
  std::fill(weights_.begin(), weights_.end(), 0.0f);
  for (std::size_t t = 0; t < asset_.targets.size(); ++t) {
    weights_[t] = asset_.targets[t].default_weight;
  }
  std::array<double, kBlendshapeCount> blendshapes = state.blendshapes;
  // Gaze also drives the lids' eyeLook* targets, as far as the face state does not already.
  const auto raise = [&](Blendshape b, double angle) {
    const double w = std::clamp(angle / options_.eye_look_full_rad, 0.0, 1.0);
    double& current = blendshapes[static_cast<std::size_t>(b)];
    current = std::max(current, w);
  };
  raise(Blendshape::kEyeLookOutLeft, state.left_eye.yaw);
  raise(Blendshape::kEyeLookInLeft, -state.left_eye.yaw);
  raise(Blendshape::kEyeLookInRight, state.right_eye.yaw);
  raise(Blendshape::kEyeLookOutRight, -state.right_eye.yaw);
  raise(Blendshape::kEyeLookUpLeft, state.left_eye.pitch);
  raise(Blendshape::kEyeLookDownLeft, -state.left_eye.pitch);
  raise(Blendshape::kEyeLookUpRight, state.right_eye.pitch);
  raise(Blendshape::kEyeLookDownRight, -state.right_eye.pitch);
  for (int b = 0; b < kBlendshapeCount; ++b) {
    const double w = blendshapes[static_cast<std::size_t>(b)];
    if (w == 0.0) continue;
    for (const Drive& d : drives_[static_cast<std::size_t>(b)]) {
      weights_[static_cast<std::size_t>(d.target)] += static_cast<float>(w) * d.weight;
    }
  }
  for (float& w : weights_) w = std::clamp(w, -1.0f, 1.0f);
  morpher_.Apply(weights_);

  const std::array<float, 9> rotations[2] = {EyeRotation(state.left_eye),
                                             EyeRotation(state.right_eye)};
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const int eye = eye_of_primitive_[static_cast<std::size_t>(parts_[i].primitive)];
    if (eye < 0) {
      WriteVertices(i, nullptr, {});
    } else {
      const gltf::Eyeball& eyeball = eye == 0 ? *asset_.left_eye : *asset_.right_eye;
      WriteVertices(i, &rotations[eye], eyeball.centre);
    }
  }
  return parts_;
}

void GltfAvatar::WriteVertices(std::size_t part_index, const std::array<float, 9>* eye_rotation,
                               const gltf::Vec3& eye_centre) {
  GltfPart& part = parts_[part_index];
  const auto p = static_cast<std::size_t>(part.primitive);
  const gltf::Mat4& world_from_mesh = asset_.primitives[p].world_from_mesh;
  const bool identity = IsIdentity(world_from_mesh);
  const std::span<const gltf::Vec3> positions = morpher_.positions(p);
  const std::span<const gltf::Vec3> normals = morpher_.normals(p);
  for (std::size_t v = 0; v < positions.size(); ++v) {
    gltf::Vec3 position = positions[v];
    gltf::Vec3 normal = normals[v];
    if (eye_rotation != nullptr) {
      const gltf::Vec3 r =
          Rotate(*eye_rotation,
                 {position.x - eye_centre.x, position.y - eye_centre.y, position.z - eye_centre.z});
      position = {r.x + eye_centre.x, r.y + eye_centre.y, r.z + eye_centre.z};
      normal = Rotate(*eye_rotation, normal);
    }
    if (!identity) {
      position = world_from_mesh.TransformPoint(position);
      normal = world_from_mesh.TransformDirection(normal);
    }
    render::Vertex& out = part.mesh.vertices[v];
    out.position[0] = position.x;
    out.position[1] = position.y;
    out.position[2] = position.z;
    out.normal[0] = normal.x;
    out.normal[1] = normal.y;
    out.normal[2] = normal.z;
  }
}

render::Mat4 GltfAvatar::HeadModelMatrix(const HeadMotion& motion) const {
  // The built-in head's rotation (camera axes to the head frame), about the pivot.
  HeadMotion rotation_only = motion;
  rotation_only.tx = rotation_only.ty = rotation_only.tz = 0.0;
  render::Mat4 m = avatar::HeadModelMatrix(rotation_only);
  const gltf::Vec3& c = neck_pivot_;
  // world = R (p - c) + c + t
  const float rc[3] = {m[0] * c.x + m[4] * c.y + m[8] * c.z, m[1] * c.x + m[5] * c.y + m[9] * c.z,
                       m[2] * c.x + m[6] * c.y + m[10] * c.z};
  const auto scale = static_cast<float>(units_per_mm());
  m[12] = c.x - rc[0] + scale * static_cast<float>(motion.tx);
  m[13] = c.y - rc[1] - scale * static_cast<float>(motion.ty);
  m[14] = c.z - rc[2] - scale * static_cast<float>(motion.tz);
  return m;
}

}  // namespace avp::avatar
