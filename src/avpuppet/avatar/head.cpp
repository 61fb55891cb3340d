#include "avpuppet/avatar/head.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "avpuppet/avatar/tongue_rig.h"

namespace avp::avatar {
namespace {

using render::Mesh;
using render::Vertex;

constexpr double kPi = std::numbers::pi;

struct V3 {
  double x = 0, y = 0, z = 0;
  V3 operator+(const V3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  V3 operator-(const V3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  V3 operator*(double s) const { return {x * s, y * s, z * s}; }
};
double Dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 Cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double Length(const V3& a) { return std::sqrt(Dot(a, a)); }

struct Rgb {
  double r, g, b;
};
Rgb Mix(const Rgb& a, const Rgb& b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

// Colours in this file are written as sRGB values (as picked on a screen); the renderer works in
// linear light. Converted once, when the rest geometry is built, not per frame.
Rgb Linear(const Rgb& c) {
  return {render::LinearFromSrgb(static_cast<float>(c.r)),
          render::LinearFromSrgb(static_cast<float>(c.g)),
          render::LinearFromSrgb(static_cast<float>(c.b))};
}

double Clamp01(double t) { return std::clamp(t, 0.0, 1.0); }
double Smooth(double edge0, double edge1, double x) {
  const double t = Clamp01((x - edge0) / (edge1 - edge0));
  return t * t * (3.0 - 2.0 * t);
}
double Gauss(double x, double y, double cx, double cy, double sx, double sy) {
  const double dx = (x - cx) / sx, dy = (y - cy) / sy;
  return std::exp(-(dx * dx + dy * dy));
}

// Rotation about an axis parallel to x through `pivot`; positive turns +y towards -z... i.e.
// the jaw's opening direction for points in front of and below the pivot.
V3 RotateX(const V3& p, const V3& pivot, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const V3 d = p - pivot;
  return pivot + V3{d.x, d.y * c - d.z * s, d.y * s + d.z * c};
}

// --- Anatomy (mm) ----------------------------------------------------------------------------
constexpr V3 kSkullCentre{0.0, 10.0, 0.0};
constexpr double kSkullRx = 74.0, kSkullRy = 108.0, kSkullRz = 88.0;
constexpr double kMouthY = -32.0;         // mouth centre height
constexpr V3 kJawPivot{0.0, 0.0, -10.0};  // the condyle axis
constexpr double kEyeX = 32.0, kEyeY = 30.0, kEyeZ = 66.5, kEyeRadius = 12.0;
constexpr double kLidRadius = 12.9;

// The mouth volume the tongue must stay in: an ellipsoid, carried by half the jaw's rotation
// (the bag around it has its upper half on the skull and its lower half on the jaw). The bag
// itself lies on a larger ellipsoid around it (kBagScale), so the tongue never touches it.
constexpr V3 kCavityCentre{0.0, kMouthY - 4.0, 56.0};
constexpr double kCavityRx = 22.0, kCavityRy = 14.0, kCavityRz = 26.0;
constexpr double kBagScale = 1.15;
constexpr double kCavityJawShare = 0.5;
// The tongue's space inside it: smaller, and shorter at the front, where the bag narrows into
// the lips (the tongue tip stays behind the teeth).
constexpr V3 kTongueCentre{0.0, kMouthY - 4.0, 52.0};
constexpr double kTongueRx = 21.0, kTongueRy = 13.0, kTongueRz = 20.0;

// The rig: how far each control moves the mesh. Lengths in mm, angles in degrees; "per unit"
// is per unit of the control (AvatarControls).
constexpr double kJawMinDeg = -2.0, kJawMaxDeg = 30.0;  // jaw_deg is clamped to this
constexpr double kRoundingLimit = 1.5;                  // |lip_rounding| at most
constexpr double kLipGatherPerRounding = 0.30;          // share of x taken in by rounding, per unit
constexpr double kLipSpreadPerRounding = 0.12;          // share of x let out by spreading, per unit
constexpr double kLipProtrusionMm = 7.0;                // outer lips forward, per unit of rounding
constexpr double kLipSpreadForwardMm = 2.0;             // outer lips forward, per unit of spreading
constexpr double kRoundedOpeningMm = 1.6;               // vertical opening at the centre, per unit
constexpr double kRoundedOpeningHalfWidthMm = 30.0;     // the opening fades to 0 at |x| = this
constexpr double kLipClosingJawShare = 0.92;  // share of the jaw rotation closing takes back
constexpr double kLipClosingLiftMm = 1.8;     // lower lip lift at full closing
constexpr double kUpperLidOpenDeg = 30.0;     // upper lid edge above the eye's axis, open
constexpr double kUpperLidTravelDeg = 45.0;   // ... and how far it comes down when closed
constexpr double kLowerLidOpenDeg = -24.0;    // lower lid edge, open
constexpr double kLowerLidTravelDeg = 10.0;   // ... and how far it rises when closed
constexpr double kUpperLidBackDeg = 125.0, kLowerLidBackDeg = -120.0;  // the lids' far ends
constexpr double kTongueDorsumSideMmPerTd = 1.5;  // ... either side of the middle
constexpr double kTongueBladeMmPerTtv = 1.2, kTongueBladeMmPerTth = 1.0;  // the blade follows
constexpr double kTongueJawShareMin = 0.5, kTongueJawShareMax = 1.2;
constexpr double kTongueLiftMmPerJh = 1.0;

const Rgb kSkin{0.87, 0.67, 0.56};
const Rgb kLipColour{0.70, 0.34, 0.34};
const Rgb kHair{0.24, 0.16, 0.11};
const Rgb kMouthInside{0.22, 0.05, 0.06};

// The face's height field: depth z of the front surface at (x, y), with its sculpted features
// (nose, brows, cheeks, chin, eye sockets), fading into the skull ellipsoid at the outline.
double Ellipse(double x, double y) {
  const double ex = x / kSkullRx, ey = (y - kSkullCentre.y) / kSkullRy;
  return ex * ex + ey * ey;
}

double FaceDepth(double x, double y) {
  const double e = Ellipse(x, y);
  const double base = kSkullCentre.z + kSkullRz * std::sqrt(std::max(0.0, 1.0 - e));
  const double ax = std::abs(x);
  double bump = 0.0;
  // The lower face stands forward of the skull ellipsoid (muzzle and chin).
  bump += 11.0 * Gauss(x, y, 0, -42, 40, 30);
  bump += 15.0 * Gauss(x, y, 0, -66, 22, 14);
  // Cheekbones, brow ridge, glabella.
  bump += 6.0 * Gauss(ax, y, 40, 4, 16, 13);
  bump += 4.5 * Gauss(ax, y, 28, 45, 20, 6);
  bump += 3.0 * Gauss(x, y, 0, 40, 10, 8);
  // Eye sockets, deep enough for the eyeballs to sit in.
  bump -= 10.0 * Gauss(ax, y, kEyeX, kEyeY - 1, 15, 10);
  // The nose: a ridge from the bridge (y 36) down to the tip (y 0), wider and higher as it
  // descends, a rounded tip and the wings of the nostrils.
  const double along = Clamp01((36.0 - y) / 38.0);
  const double window = Smooth(-8.0, -1.0, y) * (1.0 - Smooth(36.0, 44.0, y));
  const double width = 5.5 + 4.0 * along;
  bump += (4.0 + 15.0 * std::pow(along, 1.4)) * std::exp(-(x / width) * (x / width)) * window;
  bump += 6.0 * Gauss(x, y, 0, 1, 8, 6);
  bump += 7.0 * Gauss(ax, y, 11.5, -3, 6, 5);
  // The philtrum's gentle ridge above the upper lip.
  bump += 1.5 * Gauss(x, y, 0, -20, 6, 5);
  return base + bump * (1.0 - Smooth(0.72, 0.97, e));
}

// Skin colour at a rest position: lips are coloured by ring, the rest here.
Rgb SkinColour(const V3& p) {
  Rgb c = kSkin;
  // Hair: over the top and back of the skull, hairline above the forehead and the ears.
  const double hairline = p.z > 30.0 ? 78.0 - 0.15 * std::abs(p.x) : 38.0 - 0.3 * p.z;
  const double hair = Smooth(hairline - 4.0, hairline + 4.0, p.y);
  c = Mix(c, kHair, hair);
  // A little warmth on the cheeks.
  c = Mix(c, Rgb{0.86, 0.56, 0.52}, 0.25 * Gauss(std::abs(p.x), p.y, 38, -8, 12, 10));
  return c;
}

// How much of a skin vertex the jaw carries.
double JawWeight(const V3& p) {
  const double below = Smooth(kMouthY + 3.0, kMouthY - 16.0, p.y);
  const double sides = 1.0 - Smooth(52.0, 72.0, std::abs(p.x));
  const double front = Smooth(-20.0, 25.0, p.z);
  return below * sides * front;
}

}  // namespace

// Rest geometry and per-vertex rig weights, built once.
struct Head::Rest {
  struct SkinVertex {
    V3 p;
    Rgb colour;
    double jaw = 0;        // jaw rotation weight
    double lower_lip = 0;  // lip closing weight
    double upper_lip = 0;  // lip raising weight
    double rounding = 0;   // lip rounding weight
    double brow = 0;       // brow raising weight
    double lip_side = 0;   // -1 lower half .. +1 upper half of the mouth
    bool inner = false;    // inside the mouth (no protrusion)
  };
  std::vector<SkinVertex> skin;
  std::vector<std::uint32_t> skin_indices;
  int segments = 0;
  int lip_inner_ring = 0;  // ring index of the inner lip contour

  struct Part {
    std::vector<V3> p;
    std::vector<Rgb> colour;
    std::vector<std::uint32_t> indices;
  };
  Part eye;  // one eyeball at the origin, radius kEyeRadius, looking down +z
  Part brows;
  Part neck;
  Part teeth_upper, teeth_lower;
};

namespace {

void AddGridIndices(std::vector<std::uint32_t>& indices, std::uint32_t first, int rows, int cols,
                    bool wrap) {
  const int col_count = wrap ? cols : cols - 1;
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c < col_count; ++c) {
      const std::uint32_t a = first + static_cast<std::uint32_t>(r * cols + c);
      const std::uint32_t b = first + static_cast<std::uint32_t>(r * cols + (c + 1) % cols);
      const std::uint32_t d = a + static_cast<std::uint32_t>(cols);
      const std::uint32_t e = b + static_cast<std::uint32_t>(cols);
      indices.insert(indices.end(), {a, d, b, b, d, e});
    }
}

// The teeth of one jaw: a band along a parabolic arch, front face, back face and biting edge.
Head::Rest::Part MakeTeeth(double top, double bottom, double front_z) {
  Head::Rest::Part part;
  constexpr int kColumns = 24;
  constexpr double kHalfWidth = 22.0, kDepth = 28.0, kThickness = 5.5;
  const double ys[4] = {top, bottom, bottom, top};  // front top, front edge, back edge, back top
  for (int row = 0; row < 4; ++row) {
    const double inset = row >= 2 ? kThickness : 0.0;
    for (int c = 0; c < kColumns; ++c) {
      const double u = -1.0 + 2.0 * c / (kColumns - 1);
      const double x = u * (kHalfWidth - inset * 0.6);
      const double z = front_z - inset - kDepth * u * u;
      part.p.push_back({x, ys[row], z});
      // Gums at the root rows, enamel elsewhere; faint gaps between teeth.
      const bool root = (row == 0 || row == 3);
      const double gap = 0.85 + 0.15 * std::abs(std::cos(u * 5.5 * kPi));
      const Rgb enamel{0.95 * gap, 0.93 * gap, 0.86 * gap};
      part.colour.push_back(root ? Rgb{0.75, 0.42, 0.42} : enamel);
    }
  }
  AddGridIndices(part.indices, 0, 4, kColumns, false);
  return part;
}

// The brows: a ribbon over each brow ridge, lying just in front of the skin, thick at the inner
// end and tapering outwards, darker along its middle.
Head::Rest::Part MakeBrows() {
  Head::Rest::Part part;
  constexpr int kColumns = 20, kRows = 4;
  for (double side : {1.0, -1.0}) {
    const std::uint32_t first = static_cast<std::uint32_t>(part.p.size());
    for (int r = 0; r < kRows; ++r) {
      const double across = -1.0 + 2.0 * r / (kRows - 1);  // -1 bottom edge .. 1 top edge
      for (int c = 0; c < kColumns; ++c) {
        const double u = double(c) / (kColumns - 1);  // 0 inner end .. 1 outer end
        const double x = side * (13.0 + 35.0 * u);
        const double centre_y = 44.5 + 5.5 * std::sin(kPi * u * 0.85) - 3.5 * u;
        const double half = 2.6 - 1.5 * u;
        const double y = centre_y + across * half;
        part.p.push_back({x, y, FaceDepth(x, y) + 0.9});
        const double edge = std::abs(across);
        part.colour.push_back(Mix(Rgb{0.22, 0.15, 0.11}, Rgb{0.36, 0.25, 0.18}, edge));
      }
    }
    std::vector<std::uint32_t> grid;
    AddGridIndices(grid, first, kRows, kColumns, false);
    // The left brow's ribbon runs the other way round: flip its triangles to face outwards.
    if (side < 0)
      for (std::size_t t = 0; t + 2 < grid.size(); t += 3) std::swap(grid[t + 1], grid[t + 2]);
    part.indices.insert(part.indices.end(), grid.begin(), grid.end());
  }
  return part;
}

Head::Rest::Part MakeEye() {
  Head::Rest::Part part;
  constexpr int kRows = 16, kCols = 24;
  for (int r = 0; r <= kRows; ++r) {
    const double theta = kPi * r / kRows;  // 0 at the front (+z), pi at the back
    for (int c = 0; c < kCols; ++c) {
      const double phi = 2.0 * kPi * c / kCols;
      part.p.push_back({kEyeRadius * std::sin(theta) * std::cos(phi),
                        kEyeRadius * std::sin(theta) * std::sin(phi),
                        kEyeRadius * std::cos(theta)});
      Rgb colour{0.94, 0.93, 0.91};
      if (theta < 0.20)
        colour = {0.05, 0.04, 0.04};  // pupil
      else if (theta < 0.50)
        colour = Mix(Rgb{0.30, 0.22, 0.15}, Rgb{0.45, 0.33, 0.22}, (theta - 0.2) / 0.3);  // iris
      else if (theta < 0.56)
        colour = {0.25, 0.2, 0.16};  // limbal ring
      part.colour.push_back(colour);
    }
  }
  AddGridIndices(part.indices, 0, kRows + 1, kCols, true);
  return part;
}

}  // namespace

Head::Head(const Options& options) {
  auto rest = std::make_shared<Rest>();
  const int segments = std::max(16, options.segments);
  rest->segments = segments;

  // Skin rings around the mouth centre: the inside of the mouth (a bag closing behind the
  // lips), the lips (inner contour to the vermilion border), the face out to the skull's
  // outline, and the back of the head to its pole.
  struct Ring {
    enum Kind { kBag, kLip, kFace, kBack } kind;
    double t;  // position within its kind, 0..1
  };
  std::vector<Ring> rings;
  constexpr int kBagRings = 7, kLipRings = 5, kBackRings = 12;
  const int face_rings = std::max(8, options.rings - kBagRings - kLipRings - kBackRings);
  for (int i = 0; i < kBagRings; ++i) rings.push_back({Ring::kBag, double(i) / kBagRings});
  rest->lip_inner_ring = static_cast<int>(rings.size());
  for (int i = 0; i < kLipRings; ++i) rings.push_back({Ring::kLip, double(i) / (kLipRings - 1)});
  for (int i = 1; i <= face_rings; ++i) rings.push_back({Ring::kFace, double(i) / face_rings});
  for (int i = 1; i < kBackRings; ++i) rings.push_back({Ring::kBack, double(i) / kBackRings});

  // Lip ring shapes (half-width, half-height above / below the mouth line) from the inner
  // contour (a closed slit) to just outside the vermilion border.
  constexpr double kLipAx[kLipRings] = {24.0, 25.2, 26.6, 27.6, 29.0};
  constexpr double kLipUp[kLipRings] = {0.7, 3.6, 7.2, 9.8, 12.5};
  constexpr double kLipDown[kLipRings] = {0.7, 4.2, 8.2, 11.4, 14.0};
  constexpr double kLipBulge[kLipRings] = {-2.5, 3.0, 4.6, 2.6, 0.4};

  const auto lip_point = [&](int k, double phi) {
    const double s = std::sin(phi), c = std::cos(phi);
    const double ay = s >= 0 ? kLipUp[k] : kLipDown[k];
    // Corners are pointed, not round: pinch the vertical extent near phi = 0 and pi.
    const double pinch = std::pow(std::abs(s), 0.8);
    return std::pair{kLipAx[k] * c, kMouthY + ay * s * pinch};
  };
  // Where a ray from the mouth centre at angle phi meets the skull outline (Ellipse = 1).
  const auto outline_point = [&](double phi) {
    const double dx = std::cos(phi), dy = std::sin(phi);
    double lo = 0.0, hi = 400.0;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (Ellipse(mid * dx, kMouthY + mid * dy) < 1.0 ? lo : hi) = mid;
    }
    return std::pair{lo * dx, kMouthY + lo * dy};
  };

  for (const Ring& ring : rings) {
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * kPi * j / segments;
      const double side = std::sin(phi);
      Rest::SkinVertex v;
      v.lip_side = side;
      const double upper = Smooth(-0.15, 0.35, side);  // 1 on the upper lip, 0 on the lower
      switch (ring.kind) {
        case Ring::kBag: {
          // From the inner lip contour back into the mouth over the bag ellipsoid, to the
          // throat. t = 0 deepest, towards 1 at the lips.
          const double depth = 1.0 - ring.t;
          const double rx = kCavityRx * kBagScale, ry = kCavityRy * kBagScale,
                       rz = kCavityRz * kBagScale;
          const double a0 = std::asin(std::min(0.95, kLipAx[0] / rx));
          const double a = a0 + (kPi - a0) * 0.93 * depth;
          v.p = kCavityCentre + V3{rx * std::sin(a) * std::cos(phi),
                                   ry * std::sin(a) * std::sin(phi), rz * std::cos(a)};
          v.colour = Mix(kLipColour, kMouthInside, Smooth(0.0, 0.35, depth));
          v.jaw = 1.0 - upper;
          const double near_lips = 1.0 - Smooth(0.1, 0.3, depth);
          v.lower_lip = (1.0 - upper) * near_lips;
          v.upper_lip = upper * near_lips;
          v.rounding = 0.5 * near_lips;
          v.inner = true;
          break;
        }
        case Ring::kLip: {
          const int k = static_cast<int>(std::lround(ring.t * (kLipRings - 1)));
          const auto [x, y] = lip_point(k, phi);
          const double fuller = side < 0 ? 1.2 : 1.0;
          v.p = {x, y, FaceDepth(x, y) + kLipBulge[k] * fuller};
          v.colour = k <= 2 ? kLipColour : (k == 3 ? Mix(kLipColour, kSkin, 0.45) : kSkin);
          v.jaw = 1.0 - upper;
          v.lower_lip = 1.0 - upper;
          v.upper_lip = upper;
          v.rounding = 1.0;
          break;
        }
        case Ring::kFace: {
          const auto [xl, yl] = lip_point(kLipRings - 1, phi);
          const auto [xo, yo] = outline_point(phi);
          const double t = std::pow(ring.t, 1.35);
          // Approach the outline slowly: the height field is steep there.
          const double s = 1.0 - std::pow(1.0 - t, 1.6);
          const double x = xl + (xo - xl) * s, y = yl + (yo - yl) * s;
          v.p = {x, y, FaceDepth(x, y)};
          v.colour = SkinColour(v.p);
          v.jaw = JawWeight(v.p);
          const double near_mouth = 1.0 - Smooth(0.0, 0.25, ring.t);
          v.lower_lip = (1.0 - upper) * near_mouth;
          v.upper_lip = upper * (1.0 - Smooth(0.0, 0.35, ring.t));
          v.rounding = near_mouth;
          v.brow = Gauss(std::abs(x), y, 30, 46, 26, 10) + 0.3 * Gauss(x, y, 0, 62, 45, 18);
          break;
        }
        case Ring::kBack: {
          const auto [xo, yo] = outline_point(phi);
          const double ox = xo / kSkullRx, oy = (yo - kSkullCentre.y) / kSkullRy;
          const double a = ring.t * kPi * 0.5;
          v.p = {kSkullRx * ox * std::cos(a), kSkullCentre.y + kSkullRy * oy * std::cos(a),
                 kSkullCentre.z - kSkullRz * std::sin(a)};
          v.colour = SkinColour(v.p);
          v.jaw = JawWeight(v.p);
          break;
        }
      }
      rest->skin.push_back(v);
    }
  }
  const int ring_count = static_cast<int>(rings.size());
  AddGridIndices(rest->skin_indices, 0, ring_count, segments, true);
  // Close both ends with a pole vertex: the throat (inside the mouth) and the back of the head.
  const auto add_pole = [&](const V3& p, const Rgb& colour, int ring, bool flip, double jaw) {
    const std::uint32_t pole = static_cast<std::uint32_t>(rest->skin.size());
    Rest::SkinVertex v;
    v.p = p;
    v.colour = colour;
    v.jaw = jaw;
    v.inner = ring == 0;
    rest->skin.push_back(v);
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t a = static_cast<std::uint32_t>(ring * segments + j);
      const std::uint32_t b = static_cast<std::uint32_t>(ring * segments + (j + 1) % segments);
      if (flip)
        rest->skin_indices.insert(rest->skin_indices.end(), {pole, b, a});
      else
        rest->skin_indices.insert(rest->skin_indices.end(), {pole, a, b});
    }
  };
  {
    add_pole(kCavityCentre - V3{0.0, 0.0, kCavityRz * kBagScale}, kMouthInside, 0, false, 0.5);
    add_pole({0.0, kSkullCentre.y, kSkullCentre.z - kSkullRz}, kHair, ring_count - 1, true, 0.0);
  }

  // The neck: a tapered tube from inside the head down out of the picture. A separate open
  // mesh (the skin stays one closed surface) that carries no rig weight.
  {
    constexpr int kNeckRings = 8, kNeckSegments = 40;
    for (int r = 0; r < kNeckRings; ++r) {
      const double t = double(r) / (kNeckRings - 1);
      const double y = -40.0 - 150.0 * t;
      const double radius_x = 54.0 + 6.0 * t, radius_z = 50.0 + 4.0 * t;
      for (int j = 0; j < kNeckSegments; ++j) {
        const double a = 2.0 * kPi * j / kNeckSegments;
        rest->neck.p.push_back({radius_x * std::cos(a), y, -14.0 + radius_z * std::sin(a)});
        rest->neck.colour.push_back(Mix(kSkin, Rgb{0.80, 0.60, 0.50}, 0.5 * t));
      }
    }
    AddGridIndices(rest->neck.indices, 0, kNeckRings, kNeckSegments, true);
  }

  rest->eye = MakeEye();
  rest->brows = MakeBrows();
  const double lip_z = FaceDepth(0, kMouthY) + kLipBulge[0];
  rest->teeth_upper = MakeTeeth(kMouthY + 9.0, kMouthY - 0.8, lip_z - 4.5);
  rest->teeth_lower = MakeTeeth(kMouthY - 9.0, kMouthY - 0.3, lip_z - 6.5);
  for (Rest::SkinVertex& v : rest->skin) v.colour = Linear(v.colour);
  for (Rest::Part* part :
       {&rest->eye, &rest->brows, &rest->neck, &rest->teeth_upper, &rest->teeth_lower})
    for (Rgb& c : part->colour) c = Linear(c);
  rest_ = std::move(rest);
}

namespace {

// `c` is linear (see Linear()).
Vertex MakeVertex(const V3& p, const Rgb& c, float alpha = 1.0f) {
  Vertex v{};
  v.position[0] = static_cast<float>(p.x);
  v.position[1] = static_cast<float>(p.y);
  v.position[2] = static_cast<float>(p.z);
  v.color[0] = static_cast<float>(c.r);
  v.color[1] = static_cast<float>(c.g);
  v.color[2] = static_cast<float>(c.b);
  v.color[3] = alpha;
  return v;
}

// Area-weighted vertex normals from the triangles.
void ComputeNormals(Mesh& mesh) {
  std::vector<V3> n(mesh.vertices.size());
  const auto pos = [&](std::uint32_t i) {
    const float* p = mesh.vertices[i].position;
    return V3{p[0], p[1], p[2]};
  };
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    const V3 face = Cross(pos(b) - pos(a), pos(c) - pos(a));
    n[a] = n[a] + face;
    n[b] = n[b] + face;
    n[c] = n[c] + face;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double len = Length(n[i]);
    const V3 unit = len > 0 ? n[i] * (1.0 / len) : V3{0, 0, 1};
    mesh.vertices[i].normal[0] = static_cast<float>(unit.x);
    mesh.vertices[i].normal[1] = static_cast<float>(unit.y);
    mesh.vertices[i].normal[2] = static_cast<float>(unit.z);
  }
}

struct TonguePose {
  std::array<V3, 5> centre;  // root to tip
  std::array<double, 5> half_width, half_height;
};

TonguePose PoseTongue(const Tongue& t, double jaw_rad) {
  TonguePose pose;
  // Rest centreline (sagittal, x = 0): root low at the back, dorsum, blade, tip behind the
  // lower incisors.
  const std::array<V3, 5> rest = {V3{0, kMouthY - 12.0, 36.0}, V3{0, kMouthY - 4.0, 45.0},
                                  V3{0, kMouthY - 2.5, 55.0}, V3{0, kMouthY - 5.0, 64.0},
                                  V3{0, kMouthY - 7.0, 70.0}};
  pose.half_width = {13.0, 17.0, 17.0, 13.0, 7.0};
  pose.half_height = {7.0, 8.0, 7.0, 4.5, 2.5};
  for (int i = 0; i < 5; ++i) {
    V3 p = rest[i];
    const double body = i >= 1 && i <= 3 ? 1.0 : 0.5;
    p.z += tongue_rig::kBodyMmPerTb * t.tb * body;  // body front/back
    p.y += (i == 2               ? tongue_rig::kDorsumMmPerTd
            : (i == 1 || i == 3) ? kTongueDorsumSideMmPerTd
                                 : 0.0) *
           t.td;  // dorsum bunching
    if (i == 4) {
      p.y += tongue_rig::kTipMmPerTt * t.ttv;
      p.z += tongue_rig::kTipMmPerTt * t.tth;
    }
    if (i == 3) {
      p.y += kTongueBladeMmPerTtv * t.ttv;
      p.z += kTongueBladeMmPerTth * t.tth;
    }
    // The tongue rides on the jaw; JH scales how much of the jaw's rotation it follows.
    p = RotateX(p, kJawPivot,
                jaw_rad * std::clamp(tongue_rig::kJawShare + tongue_rig::kJawSharePerJh * t.jh,
                                     kTongueJawShareMin, kTongueJawShareMax));
    p.y += kTongueLiftMmPerJh * t.jh;
    pose.centre[static_cast<std::size_t>(i)] = p;
  }
  return pose;
}

// Keeps a tongue point (with its cross-section) inside the cavity ellipsoid, whose floor follows
// the jaw.
V3 KeepInside(V3 p, double half_height, double jaw_rad) {
  // Work in the frame that follows the cavity's share of the jaw's rotation.
  const V3 q = RotateX(p, kJawPivot, -kCavityJawShare * jaw_rad);
  const double ry = kTongueRy - 0.5 * half_height;
  const V3 d = q - kTongueCentre;
  const double e = (d.x / kTongueRx) * (d.x / kTongueRx) + (d.y / ry) * (d.y / ry) +
                   (d.z / kTongueRz) * (d.z / kTongueRz);
  if (e <= 1.0) return p;
  const V3 inside = kTongueCentre + d * (0.999 / std::sqrt(e));
  return RotateX(inside, kJawPivot, kCavityJawShare * jaw_rad);
}

}  // namespace

const HeadMeshes& Head::Pose(const AvatarControls& controls) {
  const Rest& rest = *rest_;
  const double jaw = std::clamp(controls.jaw_deg, kJawMinDeg, kJawMaxDeg) * kPi / 180.0;
  const double closing = Clamp01(controls.lip_closing);
  const double rounding = std::clamp(controls.lip_rounding, -kRoundingLimit, kRoundingLimit);

  // --- Skin -----------------------------------------------------------------------------------
  Mesh& skin = posed_.skin;
  skin.vertices.resize(rest.skin.size());
  skin.indices = rest.skin_indices;
  for (std::size_t i = 0; i < rest.skin.size(); ++i) {
    const Rest::SkinVertex& v = rest.skin[i];
    V3 p = v.p;
    // Rounding gathers the lips towards the midline and pushes them forward; spreading (< 0)
    // widens them a little.
    if (v.rounding > 0) {
      const double r = rounding * v.rounding;
      const double gather = r > 0 ? kLipGatherPerRounding * r : kLipSpreadPerRounding * r;
      p.x *= 1.0 - gather;
      if (!v.inner) p.z += (r > 0 ? kLipProtrusionMm : kLipSpreadForwardMm) * r;
      // Rounded lips open a little vertically at the centre.
      p.y += (r > 0 ? kRoundedOpeningMm * r : 0.0) * v.lip_side *
             (1.0 - std::abs(p.x) / kRoundedOpeningHalfWidthMm);
    }
    p.y += controls.upper_lip_raise * v.upper_lip;
    p.y += controls.brow_raise * v.brow;
    // The jaw, then the lower lip's own closing movement, which takes back part of the jaw's
    // rotation and lifts the lip against the upper one.
    const double lower = v.lower_lip;
    const double jaw_share = v.jaw * (1.0 - closing * lower * kLipClosingJawShare);
    p = RotateX(p, kJawPivot, jaw * jaw_share);
    p.y += kLipClosingLiftMm * closing * lower;
    skin.vertices[i] = MakeVertex(p, v.colour);
  }
  ComputeNormals(skin);

  // --- Neck (static) --------------------------------------------------------------------------
  Mesh& neck = posed_.neck;
  if (neck.vertices.empty()) {
    for (std::size_t i = 0; i < rest.neck.p.size(); ++i)
      neck.vertices.push_back(MakeVertex(rest.neck.p[i], rest.neck.colour[i]));
    neck.indices = rest.neck.indices;
    ComputeNormals(neck);
  }

  // --- Brows ----------------------------------------------------------------------------------
  Mesh& brows = posed_.brows;
  brows.vertices.resize(rest.brows.p.size());
  brows.indices = rest.brows.indices;
  for (std::size_t i = 0; i < rest.brows.p.size(); ++i) {
    V3 p = rest.brows.p[i];
    p.y += controls.brow_raise *
           (Gauss(std::abs(p.x), p.y, 30, 46, 26, 10) + 0.3 * Gauss(p.x, p.y, 0, 62, 45, 18));
    brows.vertices[i] = MakeVertex(p, rest.brows.colour[i]);
  }
  ComputeNormals(brows);

  // --- Eyes and lids --------------------------------------------------------------------------
  Mesh& eyes = posed_.eyes;
  eyes.vertices.clear();
  eyes.indices.clear();
  Mesh& lids = posed_.lids;
  lids.vertices.clear();
  lids.indices.clear();
  static const Rgb lash = Linear(Rgb{0.2, 0.13, 0.1});
  static const Rgb lid = Linear(Mix(kSkin, Rgb{0.8, 0.6, 0.5}, 0.3));
  for (int e = 0; e < 2; ++e) {
    // e = 0: the avatar's left eye (+x), e = 1: its right.
    const V3 centre{e == 0 ? kEyeX : -kEyeX, kEyeY, kEyeZ};
    const std::uint32_t first = static_cast<std::uint32_t>(eyes.vertices.size());
    for (std::size_t i = 0; i < rest.eye.p.size(); ++i) {
      Vertex v = MakeVertex(centre + rest.eye.p[i], rest.eye.colour[i]);
      const V3 n = rest.eye.p[i] * (1.0 / kEyeRadius);
      v.normal[0] = static_cast<float>(n.x);
      v.normal[1] = static_cast<float>(n.y);
      v.normal[2] = static_cast<float>(n.z);
      eyes.vertices.push_back(v);
    }
    for (std::uint32_t index : rest.eye.indices) eyes.indices.push_back(first + index);

    // Lids: spherical shells just outside the eyeball, as bands of angle about the eye's
    // horizontal axis; the upper lid's edge comes down over the eye as it closes.
    const double closure = Clamp01(controls.eyelid.*Eyelids::kChannels[std::size_t(e)].member);
    const double upper_edge = (kUpperLidOpenDeg - kUpperLidTravelDeg * closure) * kPi / 180.0;
    const double lower_edge = (kLowerLidOpenDeg + kLowerLidTravelDeg * closure) * kPi / 180.0;
    struct Band {
      double from, to;  // angles about x, from the edge outwards
    };
    const Band bands[2] = {{upper_edge, kUpperLidBackDeg * kPi / 180.0},
                           {lower_edge, kLowerLidBackDeg * kPi / 180.0}};
    for (const Band& band : bands) {
      constexpr int kRows = 8, kCols = 22;
      const std::uint32_t base = static_cast<std::uint32_t>(lids.vertices.size());
      for (int r = 0; r < kRows; ++r) {
        // Row 1 sits 3 degrees past the edge, so the dark lash line stays thin.
        const double f = r == 0 ? 0.0 : r == 1 ? 0.03 : 0.03 + 0.97 * (r - 1) / (kRows - 2);
        const double a = band.from + (band.to - band.from) * f;
        for (int c = 0; c < kCols; ++c) {
          const double psi = (-80.0 + 160.0 * c / (kCols - 1)) * kPi / 180.0;
          const V3 d{std::sin(psi), std::cos(psi) * std::sin(a), std::cos(psi) * std::cos(a)};
          // The edge row carries the lashes' dark line; a thicker lid margin sits just behind.
          const double radius = kLidRadius + (r == 0 ? 0.0 : 0.6);
          Vertex v = MakeVertex(centre + d * radius, r == 0 ? lash : lid);
          v.normal[0] = static_cast<float>(d.x);
          v.normal[1] = static_cast<float>(d.y);
          v.normal[2] = static_cast<float>(d.z);
          lids.vertices.push_back(v);
        }
      }
      AddGridIndices(lids.indices, base, kRows, kCols, false);
    }
  }

  // --- Teeth ----------------------------------------------------------------------------------
  Mesh& teeth = posed_.teeth;
  teeth.vertices.clear();
  teeth.indices.clear();
  for (int jaw_part = 0; jaw_part < 2; ++jaw_part) {
    const Rest::Part& part = jaw_part == 0 ? rest.teeth_upper : rest.teeth_lower;
    const std::uint32_t first = static_cast<std::uint32_t>(teeth.vertices.size());
    for (std::size_t i = 0; i < part.p.size(); ++i) {
      const V3 p = jaw_part == 0 ? part.p[i] : RotateX(part.p[i], kJawPivot, jaw);
      teeth.vertices.push_back(MakeVertex(p, part.colour[i]));
    }
    for (std::uint32_t index : part.indices) teeth.indices.push_back(first + index);
  }
  ComputeNormals(teeth);

  // --- Tongue ---------------------------------------------------------------------------------
  const TonguePose tongue_pose = PoseTongue(controls.tongue, jaw);
  Mesh& tongue = posed_.tongue;
  tongue.vertices.clear();
  tongue.indices.clear();
  {
    constexpr int kSections = 14, kAround = 16;
    // Lighter on top, darker underneath: one colour per position around the section.
    static const std::array<Rgb, kAround> tongue_colours = [] {
      std::array<Rgb, kAround> colours;
      for (int a = 0; a < kAround; ++a)
        colours[static_cast<std::size_t>(a)] =
            Linear(Mix(Rgb{0.78, 0.40, 0.42}, Rgb{0.62, 0.28, 0.30},
                       0.5 - 0.5 * std::sin(2.0 * kPi * a / kAround)));
      return colours;
    }();
    for (int s = 0; s < kSections; ++s) {
      // Catmull-Rom through the five control points.
      const double u = 4.0 * s / (kSections - 1);
      const int seg = std::min(3, static_cast<int>(u));
      const double f = u - seg;
      const auto at = [&](int i) { return tongue_pose.centre[std::clamp(i, 0, 4)]; };
      const V3 p0 = at(seg - 1), p1 = at(seg), p2 = at(seg + 1), p3 = at(seg + 2);
      const double f2 = f * f, f3 = f2 * f;
      const V3 c = (p1 * 2.0 + (p2 - p0) * f + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * f2 +
                    (p1 * 3.0 - p0 - p2 * 3.0 + p3) * f3) *
                   0.5;
      const auto lerp_at = [&](const std::array<double, 5>& values) {
        return values[static_cast<std::size_t>(seg)] * (1 - f) +
               values[static_cast<std::size_t>(seg + 1)] * f;
      };
      double half_w = lerp_at(tongue_pose.half_width), half_h = lerp_at(tongue_pose.half_height);
      if (s == kSections - 1) half_w *= 0.6, half_h *= 0.6;  // a rounded tip
      for (int a = 0; a < kAround; ++a) {
        const double ang = 2.0 * kPi * a / kAround;
        // Flat underside, domed top.
        const double up = std::sin(ang);
        const V3 offset{half_w * std::cos(ang), half_h * (up > 0 ? up : 0.8 * up), 0.0};
        const V3 p = KeepInside(c + offset, half_h, jaw);
        tongue.vertices.push_back(MakeVertex(p, tongue_colours[static_cast<std::size_t>(a)]));
      }
    }
    AddGridIndices(tongue.indices, 0, kSections, kAround, true);
  }
  ComputeNormals(tongue);
  return posed_;
}

std::pair<render::Vec3, render::Vec3> Head::RestOuterEyeCorners() {
  // The lids meet about 0.85 of the eyeball's radius out from its centre, a little in front of
  // its equator.
  const float x = float(kEyeX + 0.85 * kEyeRadius);
  const float z = float(kEyeZ + 0.45 * kEyeRadius);
  return {{-x, float(kEyeY), z}, {x, float(kEyeY), z}};
}

HeadMeasures Head::Measure(const AvatarControls& controls) {
  const HeadMeshes& m = Pose(controls);
  const Rest& rest = *rest_;
  HeadMeasures out;
  const auto skin_point = [&](int ring, int segment) {
    const float* p =
        m.skin.vertices[static_cast<std::size_t>(ring * rest.segments + segment)].position;
    return V3{p[0], p[1], p[2]};
  };
  // Inner lip contour: segment segments/4 is the top of the mouth, 3/4 the bottom.
  const V3 top = skin_point(rest.lip_inner_ring, rest.segments / 4);
  const V3 bottom = skin_point(rest.lip_inner_ring, 3 * rest.segments / 4);
  out.lip_gap_mm = std::max(0.0, top.y - bottom.y);
  out.mouth_width_mm = Length(skin_point(rest.lip_inner_ring, 0) -
                              skin_point(rest.lip_inner_ring, rest.segments / 2));
  // The tongue against the cavity it must stay in.
  const double jaw = std::clamp(controls.jaw_deg, kJawMinDeg, kJawMaxDeg) * kPi / 180.0;
  for (const Vertex& v : m.tongue.vertices) {
    const V3 p{v.position[0], v.position[1], v.position[2]};
    const V3 q = RotateX(p, kJawPivot, -kCavityJawShare * jaw) - kTongueCentre;
    const double e =
        std::sqrt((q.x / kTongueRx) * (q.x / kTongueRx) + (q.y / kTongueRy) * (q.y / kTongueRy) +
                  (q.z / kTongueRz) * (q.z / kTongueRz));
    out.tongue_outside_mm = std::max(out.tongue_outside_mm, (e - 1.0) * kTongueRy);
  }
  for (int e = 0; e < 2; ++e) {
    const auto lid = Eyelids::kChannels[std::size_t(e)].member;
    const double closure = Clamp01(controls.eyelid.*lid);
    // The visible eye spans the lid edges' angles; the upper lid's travel covers it.
    const double open_span = 30.0 + 24.0, span = (30.0 - 45.0 * closure) - (-24.0 + 10.0 * closure);
    out.lid_cover.*lid = Clamp01(1.0 - span / open_span);
  }
  return out;
}

std::size_t HeadMeshes::TriangleCount() const {
  std::size_t n = 0;
  for (const render::Mesh* m : {&skin, &eyes, &lids, &brows, &teeth, &tongue, &neck})
    n += m->indices.size() / 3;
  return n;
}

std::array<float, 16> HeadModelMatrix(const HeadMotion& motion) {
  // OpenFace's Euler angles in camera axes (x right, y down, z away), camera_from_head =
  // Rx Ry Rz as articulatory::CameraFromHead has them, carried into the head frame (y up, z
  // towards the viewer) by F = diag(1, -1, -1): F Rx(a) Ry(b) Rz(c) F = Rx(a) Ry(-b) Rz(-c), so
  // pitch keeps its sign, yaw and roll flip; so do y and z translation.
  const double rx = motion.rx, ry = -motion.ry, rz = -motion.rz;
  const double cx = std::cos(rx), sx = std::sin(rx), cy = std::cos(ry), sy = std::sin(ry);
  const double cz = std::cos(rz), sz = std::sin(rz);
  // R = Rx * Ry * Rz
  const double r[3][3] = {
      {cy * cz, -cy * sz, sy},
      {cx * sz + sx * sy * cz, cx * cz - sx * sy * sz, -sx * cy},
      {sx * sz - cx * sy * cz, sx * cz + cx * sy * sz, cx * cy},
  };
  std::array<float, 16> m{};
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row)
      m[static_cast<std::size_t>(col * 4 + row)] = static_cast<float>(r[row][col]);
  m[12] = static_cast<float>(motion.tx);
  m[13] = static_cast<float>(-motion.ty);
  m[14] = static_cast<float>(-motion.tz);
  m[15] = 1.0f;
  return m;
}

}  // namespace avp::avatar
