// Fast approximate antialiasing (FXAA, after Lottes 2009/2011) of a rendered 8-bit BGR image, on
// the CPU: a cheaper stand-in for multisampling on llvmpipe, where 4x MSAA doubles the cost of an
// ICT frame (docs/measurements.md). Where the luma's local contrast marks an edge, the pixel is
// blended with its neighbour across the edge by how far along the edge's stair step it lies
// (found by walking along the edge to both of its ends) or by how much it stands out of its
// 3x3 neighbourhood (sub-pixel features), whichever is more. Flat regions are left exactly as
// they are.
#pragma once

#include "avpuppet/core/types.h"

namespace avp::render {

struct FxaaOptions {
  double edge_threshold = 0.125;     // local luma contrast, relative to the local maximum...
  double edge_threshold_min = 0.03;  // ...and absolute (0..1), under which nothing is done
  double subpixel = 0.75;            // how much sub-pixel aliasing is removed (0: none)
  int max_search = 12;               // steps along an edge to each side (growing: 1 1 1 1 1 2 ..)
};

// Filters `image` (3-channel BGR) in place; other images are left alone.
void Fxaa(Image& image, const FxaaOptions& options = {});

}  // namespace avp::render
