#include "avpuppet/render/fxaa.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace avp::render {

namespace {

// Steps along the edge, in pixels, as FXAA's quality presets grow them.
constexpr int kSteps[] = {1, 1, 1, 1, 1, 2, 2, 2, 2, 4, 4, 8};

}  // namespace

void Fxaa(Image& image, const FxaaOptions& options) {
  if (image.channels() != 3 || image.width() < 3 || image.height() < 3) return;
  const int w = image.width(), h = image.height();
  // Luma (Rec. 601 weights on the encoded values), 0..1.
  std::vector<float> luma(std::size_t(w) * std::size_t(h));
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* p = image.row(y);
    for (int x = 0; x < w; ++x, p += 3)
      luma[std::size_t(y) * std::size_t(w) + std::size_t(x)] =
          (0.114f * p[0] + 0.587f * p[1] + 0.299f * p[2]) / 255.0f;
  }
  const auto L = [&](int x, int y) {
    x = std::clamp(x, 0, w - 1), y = std::clamp(y, 0, h - 1);
    return luma[std::size_t(y) * std::size_t(w) + std::size_t(x)];
  };
  const Image source = image;
  const int max_search = std::clamp(options.max_search, 1, int(std::size(kSteps)));
  for (int y = 0; y < h; ++y) {
    std::uint8_t* out = image.row(y);
    for (int x = 0; x < w; ++x) {
      const float m = L(x, y), n = L(x, y - 1), s = L(x, y + 1), e = L(x + 1, y), wl = L(x - 1, y);
      const float hi = std::max({m, n, s, e, wl}), lo = std::min({m, n, s, e, wl});
      const float range = hi - lo;
      if (range < std::max(float(options.edge_threshold_min), float(options.edge_threshold) * hi))
        continue;
      const float nw = L(x - 1, y - 1), ne = L(x + 1, y - 1), sw = L(x - 1, y + 1),
                  se = L(x + 1, y + 1);
      // Sub-pixel: how far the pixel stands out of its neighbourhood's low-pass.
      const float average = (2 * (n + s + e + wl) + nw + ne + sw + se) / 12.0f;
      const float standout = std::clamp(std::abs(average - m) / range, 0.0f, 1.0f);
      const float smooth = (-2 * standout + 3) * standout * standout;
      const float subpixel = smooth * smooth * float(options.subpixel);
      // The edge's direction: a horizontal edge changes most from row to row.
      const float horizontal =
          2 * std::abs(n + s - 2 * m) + std::abs(nw + sw - 2 * wl) + std::abs(ne + se - 2 * e);
      const float vertical =
          2 * std::abs(wl + e - 2 * m) + std::abs(nw + ne - 2 * n) + std::abs(sw + se - 2 * s);
      const bool horizontal_edge = horizontal >= vertical;
      // The side of the pixel the edge lies on: towards the steeper neighbour across it.
      const float before = horizontal_edge ? n : wl, after = horizontal_edge ? s : e;
      const bool towards_before = std::abs(before - m) >= std::abs(after - m);
      const float gradient = 0.25f * std::max(std::abs(before - m), std::abs(after - m));
      const int across = towards_before ? -1 : 1;  // the neighbour's offset across the edge
      const float local = 0.5f * (m + (towards_before ? before : after));
      // Walk along the edge (between this row/column and the neighbour's) to both of its ends:
      // where the two lumas' mean leaves the local average by more than the gradient.
      const auto edge_luma = [&](int along) {
        return horizontal_edge ? 0.5f * (L(x + along, y) + L(x + along, y + across)) - local
                               : 0.5f * (L(x, y + along) + L(x + across, y + along)) - local;
      };
      int negative = 0, positive = 0;
      float end_negative = 0, end_positive = 0;
      bool done_negative = false, done_positive = false;
      for (int i = 0; i < max_search && !(done_negative && done_positive); ++i) {
        if (!done_negative) {
          negative += kSteps[i];
          end_negative = edge_luma(-negative);
          done_negative = std::abs(end_negative) >= gradient;
        }
        if (!done_positive) {
          positive += kSteps[i];
          end_positive = edge_luma(positive);
          done_positive = std::abs(end_positive) >= gradient;
        }
      }
      const bool nearer_negative = negative < positive;
      const float distance = float(std::min(negative, positive));
      const float thickness = float(negative + positive);
      float offset = 0.5f - distance / thickness;
      // Only where the nearer end's luma varies the other way from the centre's (the pixel is on
      // the stair step's low side of the edge there).
      const bool centre_below = m < local;
      if (((nearer_negative ? end_negative : end_positive) < 0) == centre_below) offset = 0;
      offset = std::max(offset, subpixel);
      if (offset <= 0) continue;
      const int nx = horizontal_edge ? x : std::clamp(x + across, 0, w - 1);
      const int ny = horizontal_edge ? std::clamp(y + across, 0, h - 1) : y;
      const std::uint8_t* a = source.row(y) + 3 * x;
      const std::uint8_t* b = source.row(ny) + 3 * nx;
      for (int c = 0; c < 3; ++c)
        out[3 * x + c] =
            std::uint8_t(std::lround(float(a[c]) + offset * (float(b[c]) - float(a[c]))));
    }
  }
}

}  // namespace avp::render
