#include "avpuppet/avatar/gltf_avatar.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <numbers>
#include <string_view>
#include <utility>

#include "avpuppet/avatar/face_paint.h"
#include "avpuppet/avatar/head.h"
#include "avpuppet/avatar/tongue_rig.h"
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

// The tongue rig (see gltf_avatar.h), in millimetres and Badin's units.
constexpr double kTongueParameterLimit = 3.0;
constexpr double kTongueJawFollowMin = 0.8, kTongueJawFollowMax = 1.0;
constexpr double kTongueRimFalloffMm = 10.0;  // the rig fades out over this towards the rim
constexpr double kTongueGridCellMm = 1.0;     // the free-space grid
constexpr double kTongueGridReachMm = 15.0;   // how far beyond the tongue the grid reaches

struct GltfAvatar::TongueRig {
  std::size_t part = 0;
  std::vector<std::uint32_t> vertices;  // tongue vertices of the part's mesh
  std::vector<gltf::Vec3> rest;         // their rest positions, world frame
  std::vector<float> rim_weight;        // 0 on the rim .. 1 from kTongueRimFalloffMm on
  std::vector<float> along;             // s: 0 at the root .. 1 at the tip
  // The jaw targets (those jawOpen drives) and their world-frame deltas at each tongue vertex.
  std::vector<int> jaw_targets;
  std::vector<std::vector<gltf::Vec3>> jaw_deltas;
  // The island's triangles in welded local indices (copies of a point share one), for normals.
  std::vector<std::uint32_t> welded_of;  // per tongue vertex
  std::size_t welded_count = 0;
  std::vector<std::uint32_t> triangles;
  float units_per_mm = 0.001f;
  // The free space around the tongue at rest: grid cells the tongue may move into.
  gltf::Vec3 origin;
  float cell = 0.001f;
  int nx = 0, ny = 0, nz = 0;
  // Per cell: a surface or in front of the teeth, within a cell of a surface, or open. The
  // march never crosses a wall (steps of half a cell, walls at least three cells thick with
  // their margins), so the open cells a vertex reaches are those of the mouth it starts in.
  enum : std::uint8_t { kWall = 0, kFree = 1, kMargin = 2 };
  std::vector<std::uint8_t> free;

  // Whether a vertex that started in state `start` may be in cell c: open cells, and the margin
  // for a vertex that started in it (or on a surface: the tongue touches the floor).
  bool Allowed(long c, std::uint8_t start) const {
    if (c < 0) return false;
    const std::uint8_t state = free[static_cast<std::size_t>(c)];
    return state == kFree || (state == kMargin && start != kFree);
  }

  long Cell(const gltf::Vec3& p) const {
    const int x = static_cast<int>(std::floor((p.x - origin.x) / cell));
    const int y = static_cast<int>(std::floor((p.y - origin.y) / cell));
    const int z = static_cast<int>(std::floor((p.z - origin.z) / cell));
    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return -1;
    return (static_cast<long>(z) * ny + y) * nx + x;
  }
};

std::unique_ptr<GltfAvatar> GltfAvatar::Load(const std::filesystem::path& path,
                                             const GltfAvatarOptions& options) {
  return std::make_unique<GltfAvatar>(gltf::LoadAvatarAsset(path), options);
}

GltfAvatar::GltfAvatar(gltf::AvatarAsset asset, const GltfAvatarOptions& options)
    : GltfAvatar(std::make_shared<const gltf::AvatarAsset>(std::move(asset)), options) {}

GltfAvatar::GltfAvatar(const GltfAvatar& prototype, CloneTag)
    : asset_(prototype.asset_),
      options_(prototype.options_),
      morpher_(*asset_),
      drives_(prototype.drives_),
      weights_(prototype.weights_),
      parts_(prototype.parts_),
      openings_(prototype.openings_),
      mouth_parts_(prototype.mouth_parts_),
      tongue_(prototype.tongue_),
      tongue_rig_(prototype.tongue_rig_),
      eye_of_primitive_(prototype.eye_of_primitive_),
      neck_pivot_(prototype.neck_pivot_),
      rest_bounds_(prototype.rest_bounds_),
      rest_landmarks_(prototype.rest_landmarks_),
      missing_warning_(prototype.missing_warning_) {
  // The prototype may have been posed; its copied parts hold that pose until this one's.
  Pose(FaceState{});
}

std::unique_ptr<GltfAvatar> GltfAvatar::Clone() const {
  return std::unique_ptr<GltfAvatar>(new GltfAvatar(*this, CloneTag{}));
}

GltfAvatar::GltfAvatar(std::shared_ptr<const gltf::AvatarAsset> asset,
                       const GltfAvatarOptions& options)
    : asset_(std::move(asset)), options_(options), morpher_(*asset_) {
  if (!asset_) throw std::invalid_argument("GltfAvatar: no asset");
  weights_.assign(asset_->targets.size(), 0.0f);
  MapBlendshapes();

  // The skin: the material of the face that carries the landmarks, else of the largest opaque
  // primitive.
  int skin_material = -1;
  if (!asset_->landmarks68.empty()) {
    skin_material =
        asset_->primitives[static_cast<std::size_t>(asset_->landmarks68[0].primitive)].material;
  } else {
    std::size_t most = 0;
    for (const gltf::Primitive& p : asset_->primitives) {
      const bool opaque =
          p.material < 0 || asset_->materials[static_cast<std::size_t>(p.material)].alpha_mode ==
                                gltf::AlphaMode::kOpaque;
      if (opaque && p.indices.size() > most) {
        most = p.indices.size();
        skin_material = p.material;
      }
    }
  }

  eye_of_primitive_.assign(asset_->primitives.size(), -1);
  for (int side = 0; side < 2; ++side) {
    const std::optional<gltf::Eyeball>& eye = side == 0 ? asset_->left_eye : asset_->right_eye;
    if (!eye) continue;
    for (int p : eye->primitives) eye_of_primitive_[static_cast<std::size_t>(p)] = side;
  }

  rest_bounds_.min = {1e30f, 1e30f, 1e30f};
  rest_bounds_.max = {-1e30f, -1e30f, -1e30f};
  for (std::size_t i = 0; i < asset_->primitives.size(); ++i) {
    const gltf::Primitive& p = asset_->primitives[i];
    gltf::Material material;
    material.metallic_factor = 0.0f;  // glTF's default material is metallic; a face is not
    if (p.material >= 0) material = asset_->materials[static_cast<std::size_t>(p.material)];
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
  if (asset_->landmarks68.size() == 68) {
    for (int id = 0; id < 68; ++id) rest_landmarks_.push_back(Landmark(id).value_or(gltf::Vec3{}));
  }
  if (options_.paint_face) PaintLipsAndBrows();
  ComputePivot();
  FindOpenings();
  RigTongue();
  for (std::size_t o = 0; o < openings_.size(); ++o) {
    if (openings_[o].aperture.empty()) continue;
    for (std::size_t p = 0; p < parts_.size(); ++p) {
      if (parts_[p].opening != static_cast<int>(o)) continue;
      MouthPart mouth{p, {}};
      for (const render::Vertex& v : parts_[p].mesh.vertices)
        mouth.color.push_back({v.color[0], v.color[1], v.color[2]});
      mouth_parts_.push_back(std::move(mouth));
    }
  }
  ShadeMouth(true);
}

void GltfAvatar::ShadeMouth(bool shade) {
  if (mouth_parts_.empty()) return;
  shade = shade && options_.shade_mouth;
  // Posed positions in millimetres (the shade's lengths).
  const float mm = static_cast<float>(1.0 / units_per_mm());
  const auto in_mm = [mm](const render::Vertex& v) {
    return gltf::Vec3{v.position[0] * mm, v.position[1] * mm, v.position[2] * mm};
  };
  MouthAperture aperture;
  if (shade) {
    std::vector<gltf::Vec3> edge;
    for (const GltfOpening& opening : openings_)
      for (const GltfOpening::PartVertex& pv : opening.aperture)
        edge.push_back(in_mm(parts_[pv.part].mesh.vertices[pv.vertex]));
    aperture = ApertureOf(edge);
  }
  for (const MouthPart& mouth : mouth_parts_) {
    std::vector<render::Vertex>& vertices = parts_[mouth.part].mesh.vertices;
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      const float light =
          shade ? static_cast<float>(MouthLight(in_mm(vertices[v]), aperture, options_.mouth_shade))
                : 1.0f;
      for (int ch = 0; ch < 3; ++ch) vertices[v].color[ch] = mouth.color[v][ch] * light;
    }
  }
}

void GltfAvatar::PaintLipsAndBrows() {
  if (rest_landmarks_.size() != 68) return;
  const int primitive = asset_->landmarks68[0].primitive;
  const gltf::Primitive& p = asset_->primitives[static_cast<std::size_t>(primitive)];
  // A face that has colours of its own keeps them.
  if (!p.colors.empty()) return;
  if (p.material >= 0 &&
      asset_->materials[static_cast<std::size_t>(p.material)].base_color_texture >= 0) {
    return;
  }
  for (GltfPart& part : parts_) {
    if (part.primitive != primitive) continue;
    std::vector<gltf::Vec3> rest(part.mesh.vertices.size());
    for (std::size_t v = 0; v < rest.size(); ++v) {
      const float* x = part.mesh.vertices[v].position;
      rest[v] = {x[0], x[1], x[2]};
    }
    const std::array<float, 3> skin = {part.material.base_color[0], part.material.base_color[1],
                                       part.material.base_color[2]};
    const std::vector<std::array<float, 3>> factor =
        PaintFace(rest, rest_landmarks_, skin, 1.0 / units_per_mm(), options_.face_paint);
    for (std::size_t v = 0; v < rest.size(); ++v) {
      for (int c = 0; c < 3; ++c) part.mesh.vertices[v].color[c] = factor[v][c];
    }
  }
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

  // The mouth's opening, where landmarks give the inner lip contour: the one whose rim is nearest.
  if (asset_->landmarks68.size() == 68) {
    std::vector<GltfOpening::PartVertex> lips;
    gltf::Vec3 centre;
    for (const gltf::LandmarkVertex& l : asset_->landmarks68) {
      if (l.id < 60 || l.id > 67) continue;
      for (std::size_t i = 0; i < parts_.size(); ++i) {
        if (parts_[i].primitive != l.primitive) continue;
        lips.push_back({static_cast<std::uint32_t>(i), l.vertex});
        const gltf::Vec3& p = positions[i][l.vertex];
        centre = {centre.x + p.x / 8, centre.y + p.y / 8, centre.z + p.z / 8};
      }
    }
    double nearest = 1e30;
    GltfOpening* mouth = nullptr;
    for (GltfOpening& opening : openings_) {
      gltf::Vec3 rim;
      for (const GltfOpening::PartVertex& pv : opening.outline) {
        const gltf::Vec3& p = positions[pv.part][pv.vertex];
        const auto n = static_cast<float>(opening.outline.size());
        rim = {rim.x + p.x / n, rim.y + p.y / n, rim.z + p.z / n};
      }
      const double d = std::hypot(rim.x - centre.x, rim.y - centre.y, rim.z - centre.z);
      if (d < nearest) {
        nearest = d;
        mouth = &opening;
      }
    }
    if (mouth != nullptr && lips.size() == 8) mouth->aperture = std::move(lips);
  }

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

void GltfAvatar::RigTongue() {
  const auto names_tongue = [&](const GltfPart& part) {
    const gltf::Primitive& p = asset_->primitives[static_cast<std::size_t>(part.primitive)];
    if (Lower(p.name).find("tongue") != std::string::npos) return true;
    return p.material >= 0 &&
           Lower(asset_->materials[static_cast<std::size_t>(p.material)].name).find("tongue") !=
               std::string::npos;
  };
  const auto names_teeth = [&](const GltfPart& part) {
    const gltf::Primitive& p = asset_->primitives[static_cast<std::size_t>(part.primitive)];
    std::string name = Lower(p.name);
    if (p.material >= 0)
      name += " " + Lower(asset_->materials[static_cast<std::size_t>(p.material)].name);
    return name.find("teeth") != std::string::npos || name.find("tooth") != std::string::npos;
  };
  const auto position = [](const GltfPart& part, std::uint32_t v) {
    const float* q = part.mesh.vertices[v].position;
    return gltf::Vec3{q[0], q[1], q[2]};
  };
  std::size_t part_index = parts_.size();
  for (std::size_t i = 0; i < parts_.size() && part_index == parts_.size(); ++i) {
    if (names_tongue(parts_[i]) && !parts_[i].mesh.indices.empty()) part_index = i;
  }
  if (part_index == parts_.size()) return;
  const GltfPart& part = parts_[part_index];
  const gltf::Primitive& primitive = asset_->primitives[static_cast<std::size_t>(part.primitive)];
  auto rig = std::make_shared<TongueRig>();
  rig->part = part_index;
  rig->units_per_mm = static_cast<float>(units_per_mm());

  // The jaw's deltas on this primitive, world frame, per target.
  std::vector<std::vector<gltf::Vec3>> jaw_full;  // [k][part vertex]
  for (const Drive& d : drives_[static_cast<std::size_t>(Blendshape::kJawOpen)]) {
    if (std::find(rig->jaw_targets.begin(), rig->jaw_targets.end(), d.target) !=
        rig->jaw_targets.end()) {
      continue;
    }
    for (const gltf::TargetDeltas& t : primitive.morphs) {
      if (t.target != d.target) continue;
      std::vector<gltf::Vec3> delta(part.mesh.vertices.size());
      for (const gltf::TargetDeltas::MovedVertex& m : t.moved) {
        delta[m.vertex] = primitive.world_from_mesh.TransformDirection(m.position_delta);
      }
      rig->jaw_targets.push_back(d.target);
      jaw_full.push_back(std::move(delta));
    }
  }
  const auto jaw_moves = [&](std::uint32_t v) {
    for (const auto& delta : jaw_full) {
      if (delta[v].x != 0.0f || delta[v].y != 0.0f || delta[v].z != 0.0f) return true;
    }
    return false;
  };

  // The island: carried by the jaw (where the asset has a jaw target) and reaching furthest back.
  int count = 0;
  const std::vector<std::uint32_t>& indices = part.mesh.indices;
  const std::vector<int> island = gltf::TriangleIslands(indices, part.mesh.vertices.size(), &count);
  std::vector<float> min_z(static_cast<std::size_t>(count), 1e30f);
  std::vector<std::uint8_t> eligible(static_cast<std::size_t>(count), 1);
  for (std::size_t t = 0; t < island.size(); ++t) {
    const auto k = static_cast<std::size_t>(island[t]);
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = indices[3 * t + static_cast<std::size_t>(c)];
      min_z[k] = std::min(min_z[k], position(part, v).z);
      if (!jaw_full.empty() && !jaw_moves(v)) eligible[k] = 0;
    }
  }
  int chosen = -1;
  for (int k = 0; k < count; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (eligible[kk] && (chosen < 0 || min_z[kk] < min_z[static_cast<std::size_t>(chosen)])) {
      chosen = k;
    }
  }
  if (chosen < 0) return;
  std::vector<std::uint32_t> island_indices;
  std::vector<std::uint8_t> in_tongue(part.mesh.vertices.size(), 0);
  for (std::size_t t = 0; t < island.size(); ++t) {
    if (island[t] != chosen) continue;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = indices[3 * t + static_cast<std::size_t>(c)];
      island_indices.push_back(v);
      in_tongue[v] = 1;
    }
  }
  std::vector<std::uint32_t> local(part.mesh.vertices.size(), 0);
  for (std::uint32_t v = 0; v < part.mesh.vertices.size(); ++v) {
    if (!in_tongue[v]) continue;
    local[v] = static_cast<std::uint32_t>(rig->vertices.size());
    rig->vertices.push_back(v);
    rig->rest.push_back(position(part, v));
  }
  const std::size_t n = rig->vertices.size();
  for (const auto& delta : jaw_full) {
    std::vector<gltf::Vec3> mine(n);
    for (std::size_t i = 0; i < n; ++i) mine[i] = delta[rig->vertices[i]];
    rig->jaw_deltas.push_back(std::move(mine));
  }
  // Welded local indices and the triangles.
  const std::vector<std::uint32_t> rep = gltf::PositionRepresentatives(rig->rest);
  rig->welded_of.resize(n);
  std::vector<std::uint32_t> welded_number(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (rep[i] == i) welded_number[i] = static_cast<std::uint32_t>(rig->welded_count++);
    rig->welded_of[i] = welded_number[rep[i]];
  }
  for (std::uint32_t v : island_indices) rig->triangles.push_back(rig->welded_of[local[v]]);

  // The rim, where the tongue joins the floor: the island's open edges (welded).
  std::vector<std::uint32_t> local_indices;
  for (std::uint32_t v : island_indices) local_indices.push_back(local[v]);
  std::vector<gltf::Vec3> rim_points;
  for (const auto& loop : gltf::BoundaryLoops(rig->rest, local_indices)) {
    for (std::uint32_t i : loop) rim_points.push_back(rig->rest[i]);
  }
  GltfTongue tongue;
  tongue.part = part_index;
  tongue.vertices = rig->vertices;
  const double falloff = kTongueRimFalloffMm * units_per_mm();
  float z_root = 1e30f, z_tip = -1e30f;
  for (const gltf::Vec3& p : rig->rest) {
    z_root = std::min(z_root, p.z);
    z_tip = std::max(z_tip, p.z);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const gltf::Vec3& p = rig->rest[i];
    double d = rim_points.empty() ? falloff : 1e30;
    for (const gltf::Vec3& r : rim_points) {
      d = std::min(d, static_cast<double>(std::hypot(p.x - r.x, p.y - r.y, p.z - r.z)));
    }
    if (d == 0.0) tongue.rim.push_back(rig->vertices[i]);
    const double u = std::clamp(d / falloff, 0.0, 1.0);
    rig->rim_weight.push_back(static_cast<float>(u * u * (3.0 - 2.0 * u)));
    rig->along.push_back(z_tip > z_root ? (p.z - z_root) / (z_tip - z_root) : 0.0f);
  }

  // The free space: a grid over the tongue's box and kTongueGridReachMm around it.
  gltf::Vec3 lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (const gltf::Vec3& p : rig->rest) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const auto reach = static_cast<float>(kTongueGridReachMm * units_per_mm());
  rig->cell = static_cast<float>(kTongueGridCellMm * units_per_mm());
  rig->origin = {lo.x - reach, lo.y - reach, lo.z - reach};
  rig->nx = static_cast<int>((hi.x - lo.x + 2 * reach) / rig->cell) + 1;
  rig->ny = static_cast<int>((hi.y - lo.y + 2 * reach) / rig->cell) + 1;
  rig->nz = static_cast<int>((hi.z - lo.z + 2 * reach) / rig->cell) + 1;
  const std::size_t cells = static_cast<std::size_t>(rig->nx) * static_cast<std::size_t>(rig->ny) *
                            static_cast<std::size_t>(rig->nz);
  std::vector<std::uint8_t> wall(cells, 0);
  const gltf::Vec3 grid_hi{rig->origin.x + static_cast<float>(rig->nx) * rig->cell,
                           rig->origin.y + static_cast<float>(rig->ny) * rig->cell,
                           rig->origin.z + static_cast<float>(rig->nz) * rig->cell};
  // Every opaque surface but the tongue's own, sampled at half a cell.
  for (std::size_t j = 0; j < parts_.size(); ++j) {
    const GltfPart& other = parts_[j];
    if (other.blend != render::BlendMode::kAuto) continue;
    const std::vector<std::uint32_t>& idx = other.mesh.indices;
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
      if (j == part_index && island[t / 3] == chosen) continue;
      const gltf::Vec3 a = position(other, idx[t]), b = position(other, idx[t + 1]),
                       c = position(other, idx[t + 2]);
      if (std::max({a.x, b.x, c.x}) < rig->origin.x || std::min({a.x, b.x, c.x}) > grid_hi.x ||
          std::max({a.y, b.y, c.y}) < rig->origin.y || std::min({a.y, b.y, c.y}) > grid_hi.y ||
          std::max({a.z, b.z, c.z}) < rig->origin.z || std::min({a.z, b.z, c.z}) > grid_hi.z) {
        continue;
      }
      const float edge = std::max({std::hypot(b.x - a.x, b.y - a.y, b.z - a.z),
                                   std::hypot(c.x - a.x, c.y - a.y, c.z - a.z),
                                   std::hypot(c.x - b.x, c.y - b.y, c.z - b.z)});
      const int steps = std::max(1, static_cast<int>(std::ceil(edge / (0.5f * rig->cell))));
      for (int u = 0; u <= steps; ++u)
        for (int v = 0; u + v <= steps; ++v) {
          const float fu = static_cast<float>(u) / static_cast<float>(steps);
          const float fv = static_cast<float>(v) / static_cast<float>(steps);
          const gltf::Vec3 q{a.x + fu * (b.x - a.x) + fv * (c.x - a.x),
                             a.y + fu * (b.y - a.y) + fv * (c.y - a.y),
                             a.z + fu * (b.z - a.z) + fv * (c.z - a.z)};
          const long cell = rig->Cell(q);
          if (cell >= 0) wall[static_cast<std::size_t>(cell)] = 1;
        }
    }
  }
  // In front of the front teeth's inner outline seen from above (the angle about the tongue's
  // centre, 1 degree bins, the nearest tooth point of each): a wall at every height.
  constexpr int kBins = 360;
  std::vector<float> lingual(kBins, 1e30f);
  std::vector<std::uint8_t> outline_wall(cells, 0);
  float cx = 0, cz = 0;
  for (const gltf::Vec3& p : rig->rest) {
    cx += p.x / static_cast<float>(n);
    cz += p.z / static_cast<float>(n);
  }
  const auto bin_of = [&](float x, float z) {
    const double angle = std::atan2(static_cast<double>(z - cz), static_cast<double>(x - cx));
    return std::clamp(static_cast<int>((angle + std::numbers::pi) / (2 * std::numbers::pi) * kBins),
                      0, kBins - 1);
  };
  for (const GltfPart& teeth : parts_) {
    if (!names_teeth(teeth)) continue;
    for (const render::Vertex& v : teeth.mesh.vertices) {
      const float x = v.position[0], z = v.position[2];
      float& r = lingual[static_cast<std::size_t>(bin_of(x, z))];
      r = std::min(r, std::hypot(x - cx, z - cz));
    }
  }
  // Each direction keeps out of its neighbours' teeth too (4 degrees either way: about 2 mm at the
  // incisors), and half a cell short of them.
  std::vector<float> limit(kBins);
  for (int b = 0; b < kBins; ++b) {
    float r = 1e30f;
    for (int d = -4; d <= 4; ++d)
      r = std::min(r, lingual[static_cast<std::size_t>((b + d + kBins) % kBins)]);
    limit[static_cast<std::size_t>(b)] = r - 0.5f * rig->cell;
  }
  // Where the asset's own rest tongue reaches further (its tip tucked under the lower incisors),
  // a cell beyond it (a degree either way, for the cells' centres).
  for (const gltf::Vec3& p : rig->rest) {
    const int b = bin_of(p.x, p.z);
    for (int d = -1; d <= 1; ++d) {
      float& r = limit[static_cast<std::size_t>((b + d + kBins) % kBins)];
      r = std::max(r, std::hypot(p.x - cx, p.z - cz) + 0.5f * rig->cell);
    }
  }
  for (int z = 0; z < rig->nz; ++z)
    for (int x = 0; x < rig->nx; ++x) {
      const float px = rig->origin.x + (static_cast<float>(x) + 0.5f) * rig->cell;
      const float pz = rig->origin.z + (static_cast<float>(z) + 0.5f) * rig->cell;
      // The front teeth's: within 60 degrees of straight ahead. Further round, the tongue's sides
      // lie over the molars' inner cusps; the cheeks (the socket) hold them.
      if (pz - cz < 0.5f * std::hypot(px - cx, pz - cz) ||
          std::hypot(px - cx, pz - cz) < limit[static_cast<std::size_t>(bin_of(px, pz))]) {
        continue;
      }
      for (int y = 0; y < rig->ny; ++y) {
        outline_wall[(static_cast<std::size_t>(z) * static_cast<std::size_t>(rig->ny) +
                      static_cast<std::size_t>(y)) *
                         static_cast<std::size_t>(rig->nx) +
                     static_cast<std::size_t>(x)] = 1;
      }
    }
  // The surfaces a cell thicker make a margin the tongue keeps out of unless it starts in it; the
  // outline and the surfaces themselves it never enters.
  const auto at = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(rig->ny) +
            static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(rig->nx) +
           static_cast<std::size_t>(x);
  };
  const auto around = [&](std::size_t c, auto&& f) {
    const int x = static_cast<int>(c % static_cast<std::size_t>(rig->nx));
    const int y = static_cast<int>((c / static_cast<std::size_t>(rig->nx)) %
                                   static_cast<std::size_t>(rig->ny));
    const int z = static_cast<int>(
        c / (static_cast<std::size_t>(rig->nx) * static_cast<std::size_t>(rig->ny)));
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int X = x + dx, Y = y + dy, Z = z + dz;
          if (X >= 0 && Y >= 0 && Z >= 0 && X < rig->nx && Y < rig->ny && Z < rig->nz) {
            f(at(X, Y, Z), std::abs(dx) + std::abs(dy) + std::abs(dz));
          }
        }
  };
  // Where the tongue lies at rest is its own, whatever else the cell holds (its tip touches the
  // lower incisors, its sides the gums).
  std::vector<std::uint8_t> at_rest(cells, 0);
  for (const gltf::Vec3& p : rig->rest) {
    const long c = rig->Cell(p);
    if (c >= 0) at_rest[static_cast<std::size_t>(c)] = 1;
  }
  for (std::size_t c = 0; c < cells; ++c) {
    if (at_rest[c]) wall[c] = 0;
  }
  std::vector<std::uint8_t> margin(cells, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    if (wall[c] == 1) around(c, [&](std::size_t m, int) { margin[m] = 1; });
  }
  for (std::size_t c = 0; c < cells; ++c) {
    if (outline_wall[c] && !at_rest[c]) wall[c] = 1;
    if (at_rest[c]) margin[c] = 1;
  }
  rig->free.assign(cells, TongueRig::kFree);
  for (std::size_t c = 0; c < cells; ++c) {
    if (wall[c]) {
      rig->free[c] = TongueRig::kWall;
    } else if (margin[c]) {
      rig->free[c] = TongueRig::kMargin;
    }
  }
  tongue_ = std::move(tongue);
  tongue_rig_ = std::move(rig);
}

void GltfAvatar::PoseTongue(const Tongue& tongue) {
  if (!tongue_rig_) return;
  const TongueRig& rig = *tongue_rig_;
  const auto limit = [](double v) {
    return std::isfinite(v) ? std::clamp(v, -kTongueParameterLimit, kTongueParameterLimit) : 0.0;
  };
  const double jh = limit(tongue.jh), tb = limit(tongue.tb), td = limit(tongue.td),
               ttv = limit(tongue.ttv), tth = limit(tongue.tth);
  const double share = std::clamp(tongue_rig::kJawShare + tongue_rig::kJawSharePerJh * jh,
                                  kTongueJawFollowMin, kTongueJawFollowMax);
  const double mm = rig.units_per_mm;
  const std::size_t n = rig.vertices.size();
  render::Mesh& mesh = parts_[rig.part].mesh;
  std::vector<gltf::Vec3> before(n), after(n);
  bool moved = false;
  for (std::size_t i = 0; i < n; ++i) {
    const float* q = mesh.vertices[rig.vertices[i]].position;
    before[i] = after[i] = {q[0], q[1], q[2]};
    const double w = rig.rim_weight[i];
    if (w == 0.0) continue;
    const double s = rig.along[i];
    const double sine = std::sin(std::numbers::pi * s);
    const double body = 0.5 + 0.5 * sine;
    const double tip = s > 0.5 ? ((s - 0.5) / 0.5) * ((s - 0.5) / 0.5) : 0.0;
    double dx = 0.0;
    double dy =
        mm * (tongue_rig::kDorsumMmPerTd * td * sine * sine + tongue_rig::kTipMmPerTt * ttv * tip);
    double dz = mm * (tongue_rig::kBodyMmPerTb * tb * body + tongue_rig::kTipMmPerTt * tth * tip);
    for (std::size_t k = 0; k < rig.jaw_targets.size(); ++k) {
      const double jw = weights_[static_cast<std::size_t>(rig.jaw_targets[k])];
      const gltf::Vec3& d = rig.jaw_deltas[k][i];
      dx += (share - 1.0) * jw * d.x;
      dy += (share - 1.0) * jw * d.y;
      dz += (share - 1.0) * jw * d.z;
    }
    dx *= w;
    dy *= w;
    dz *= w;
    const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (length == 0.0) continue;
    // As far along it as the free space goes, from the rest position (the jaw's frame),
    // sliding along a wall where the whole step would go into it.
    const gltf::Vec3& r = rig.rest[i];
    const long start_cell = rig.Cell(r);
    const std::uint8_t start = start_cell < 0 ? std::uint8_t{TongueRig::kWall}
                                              : rig.free[static_cast<std::size_t>(start_cell)];
    const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * rig.cell))));
    const double sx = dx / steps, sy = dy / steps, sz = dz / steps;
    double ox = 0, oy = 0, oz = 0;  // the displacement reached
    const auto allowed = [&](double x, double y, double z) {
      return rig.Allowed(rig.Cell({static_cast<float>(r.x + x), static_cast<float>(r.y + y),
                                   static_cast<float>(r.z + z)}),
                         start);
    };
    for (int k = 0; k < steps; ++k) {
      if (allowed(ox + sx, oy + sy, oz + sz)) {
        ox += sx;
        oy += sy;
        oz += sz;
      } else if (allowed(ox, oy + sy, oz)) {
        oy += sy;
      } else if (allowed(ox, oy, oz + sz)) {
        oz += sz;
      }
    }
    if (ox == 0.0 && oy == 0.0 && oz == 0.0) continue;
    after[i] = {static_cast<float>(before[i].x + ox), static_cast<float>(before[i].y + oy),
                static_cast<float>(before[i].z + oz)};
    moved = true;
  }
  if (!moved) return;
  // Normals: the morph's, turned by the change of the surface's own (area-weighted) normals.
  const auto normals_of = [&](const std::vector<gltf::Vec3>& p) {
    std::vector<std::array<double, 3>> welded(rig.welded_count, {0, 0, 0});
    std::vector<gltf::Vec3> at_welded(rig.welded_count);
    for (std::size_t i = 0; i < n; ++i) at_welded[rig.welded_of[i]] = p[i];
    for (std::size_t t = 0; t + 2 < rig.triangles.size(); t += 3) {
      const gltf::Vec3& a = at_welded[rig.triangles[t]];
      const gltf::Vec3& b = at_welded[rig.triangles[t + 1]];
      const gltf::Vec3& c = at_welded[rig.triangles[t + 2]];
      const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
      const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
      const double cross[3] = {uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
      for (std::uint32_t k : {rig.triangles[t], rig.triangles[t + 1], rig.triangles[t + 2]}) {
        for (int e = 0; e < 3; ++e) welded[k][static_cast<std::size_t>(e)] += cross[e];
      }
    }
    for (auto& v : welded) {
      const double length = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (length > 0) v = {v[0] / length, v[1] / length, v[2] / length};
    }
    return welded;
  };
  const auto n_before = normals_of(before);
  const auto n_after = normals_of(after);
  for (std::size_t i = 0; i < n; ++i) {
    render::Vertex& vertex = mesh.vertices[rig.vertices[i]];
    vertex.position[0] = after[i].x;
    vertex.position[1] = after[i].y;
    vertex.position[2] = after[i].z;
    const auto& nb = n_before[rig.welded_of[i]];
    const auto& na = n_after[rig.welded_of[i]];
    double nx = vertex.normal[0] + na[0] - nb[0];
    double ny = vertex.normal[1] + na[1] - nb[1];
    double nz = vertex.normal[2] + na[2] - nb[2];
    const double length = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (length > 1e-9) {
      vertex.normal[0] = static_cast<float>(nx / length);
      vertex.normal[1] = static_cast<float>(ny / length);
      vertex.normal[2] = static_cast<float>(nz / length);
    }
  }
}

std::optional<gltf::Vec3> GltfAvatar::RestLandmark(int id) const {
  if (id < 0 || static_cast<std::size_t>(id) >= rest_landmarks_.size()) return std::nullopt;
  return rest_landmarks_[static_cast<std::size_t>(id)];
}

void GltfAvatar::MapBlendshapes() {
  std::map<std::string, std::vector<int>> by_name;  // lower-case name -> targets
  for (std::size_t t = 0; t < asset_->targets.size(); ++t) {
    by_name[Lower(asset_->targets[t].name)].push_back(static_cast<int>(t));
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
          const gltf::Expression* expression = asset_->FindExpression(preset);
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
    missing_warning_ = asset_->source.filename().string() + ": no targets for " +
                       std::to_string(missing.size()) + " of " + std::to_string(kBlendshapeCount) +
                       " ARKit blendshapes: ";
    for (std::size_t i = 0; i < missing.size(); ++i) {
      missing_warning_ += (i == 0 ? "" : ", ") + missing[i];
    }
  }
}

void GltfAvatar::ComputePivot() {
  if (asset_->head) {
    neck_pivot_ = asset_->head->world_from_head.Translation();
    return;
  }
  const auto landmark = [&](int id) { return RestLandmark(id); };
  if (has_landmarks() && landmark(30) && landmark(8) && landmark(36) && landmark(45)) {
    gltf::Vec3 left, right;  // eye centres, world frame
    if (asset_->left_eye && asset_->right_eye && !asset_->left_eye->primitives.empty() &&
        !asset_->right_eye->primitives.empty()) {
      const auto world = [&](const gltf::Eyeball& eye) {
        return asset_->primitives[static_cast<std::size_t>(eye.primitives[0])]
            .world_from_mesh.TransformPoint(eye.centre);
      };
      left = world(*asset_->left_eye);
      right = world(*asset_->right_eye);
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
  for (const gltf::LandmarkVertex& l : asset_->landmarks68) {
    if (l.id != id) continue;
    const auto p = static_cast<std::size_t>(l.primitive);
    return asset_->primitives[p].world_from_mesh.TransformPoint(morpher_.positions(p)[l.vertex]);
  }
  return std::nullopt;
}

const std::vector<GltfPart>& GltfAvatar::Pose(const FaceState& state, bool shade_mouth) {
  std::fill(weights_.begin(), weights_.end(), 0.0f);
  for (std::size_t t = 0; t < asset_->targets.size(); ++t) {
    weights_[t] = asset_->targets[t].default_weight;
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
      const gltf::Eyeball& eyeball = eye == 0 ? *asset_->left_eye : *asset_->right_eye;
      WriteVertices(i, &rotations[eye], eyeball.centre);
    }
  }
  PoseTongue(state.tongue);
  ShadeMouth(shade_mouth);
  return parts_;
}

void GltfAvatar::WriteVertices(std::size_t part_index, const std::array<float, 9>* eye_rotation,
                               const gltf::Vec3& eye_centre) {
  GltfPart& part = parts_[part_index];
  const auto p = static_cast<std::size_t>(part.primitive);
  const gltf::Mat4& world_from_mesh = asset_->primitives[p].world_from_mesh;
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
