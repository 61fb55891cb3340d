// Lips and brows for a face that has no colour of its own. The ICT face (and any asset with one
// skin colour and no texture the renderer draws) is one flat skin tone: its lips show only by
// their shading, so the vermilion border, the mouth corners and the lips' shape against the skin,
// which lip-readers watch, hardly show, and it has no brows, whose movement carries prosody. This
// paints both from the asset's own 68 landmarks, as vertex colours that multiply the skin's base
// colour, so they move with every expression's morph targets.
//
// Seen from the front in the rest pose (asset frame: +Y up, face toward +Z; millimetres):
//  - lips: the vertices inside the outer lip contour (landmarks 48-59), the inner lip's surface
//    included, take `lip_srgb`; across the border the colour fades over `lip_feather_mm`
//    (centred on it), as the vermilion border of a real lip;
//  - brows: a band along each brow's landmark line (17-21, 22-26), its upper edge `brow_top_mm`
//    above the line (negative: below), its thickness narrowing from `brow_medial_mm` at the inner
//    end to `brow_lateral_mm` at the tail, faded over `brow_feather_mm` at its edges and over the
//    last `brow_tail_mm` of the tail, covered at `brow_coverage` with `brow_srgb` (hair over
//    skin). The ICT face's brow landmarks lie 22 mm above its eye corners, higher than a
//    person's brows sit over the eyes; painted there, the band drew our tracker's brow points up
//    and shook its whole fit (eval-transfer on the GRID s1 clips, per-clip brow raise r 0.95
//    unpainted -> 0.89, jaw 0.93 -> 0.92, false closures 29 -> 19 %); with the band's top 5 mm
//    below the line each r is at least the unpainted face's (docs/measurements.md).
// Only vertices in front of the face (within `depth_mm` behind the nearest landmark of the
// feature) are painted, so nothing behind the face that happens to lie in the same place seen
// from the front (the inside of the head) takes the colour.
#pragma once

#include <array>
#include <vector>

#include "avpuppet/gltf/avatar_asset.h"

namespace avp::avatar {

struct FacePaintOptions {
  std::array<float, 3> lip_srgb = {188, 110, 106};  // 0..255; skin of the ICT face: 224 172 150
  std::array<float, 3> brow_srgb = {74, 54, 42};
  double lip_feather_mm = 1.2;
  double brow_top_mm = -5.0;
  double brow_medial_mm = 7.0;
  double brow_lateral_mm = 3.0;
  double brow_feather_mm = 2.0;
  double brow_tail_mm = 8.0;
  double brow_coverage = 0.85;
  double depth_mm = 15.0;
};

// Per position (the face's vertices at rest, in `mm_per_unit` x asset units), the linear RGB
// factor that turns the skin's linear base colour `skin_linear` into the painted colour ({1, 1, 1}
// where nothing is painted). `landmarks` are the 68 iBUG landmarks at rest, same frame.
std::vector<std::array<float, 3>> PaintFace(const std::vector<gltf::Vec3>& positions,
                                            const std::vector<gltf::Vec3>& landmarks,
                                            const std::array<float, 3>& skin_linear,
                                            double mm_per_unit,
                                            const FacePaintOptions& options = {});

}  // namespace avp::avatar
