// The light inside the mouth. A rasteriser without shadows lights the tongue, the gums and the
// lining of the mouth as brightly as the cheek, so an avatar's parted lips show a bright pink
// tongue where a person's show a dark mouth with the front teeth in it: the opening reads as lip
// tissue, and a lip-reader (or our own tracker, or the pixel closure cue of
// appearance/mouth_interior.h) takes it for shut lips. Light reaches into a real mouth only
// through the lips' opening, and less the deeper and the narrower the opening.
//
// This darkens what lies inside the mouth by how far it is behind the lips' inner edge (and to
// the side of or above and below the opening), as posed each frame: `clear_mm` behind the edge
// (the front teeth) is lit as the face, deeper the light falls off with the e-folding depth
// `falloff_mm + falloff_per_gap * gap` (a wider opening lets light in deeper), down to `floor`.
// Coordinates: the asset's frame, +Y up, face toward +Z, in millimetres.
#pragma once

#include <span>

#include "avpuppet/gltf/avatar_asset.h"

namespace avp::avatar {

struct MouthShadeOptions {
  double clear_mm = 2.5;
  double falloff_mm = 1.5;
  double falloff_per_gap = 0.35;
  double floor = 0.03;
};

// The lips' opening as posed: the inner edge's box (x across, y up) and the depth of its front.
struct MouthAperture {
  double centre_x = 0, half_width = 0, top = 0, bottom = 0, front_z = 0;
  double gap() const { return top - bottom; }
};

// From the inner lip edge's points (at least one), millimetres.
MouthAperture ApertureOf(std::span<const gltf::Vec3> inner_edge_mm);

// The share of the face's light (0..1) reaching `point_mm` inside the mouth.
double MouthLight(const gltf::Vec3& point_mm, const MouthAperture& aperture,
                  const MouthShadeOptions& options = {});

}  // namespace avp::avatar
