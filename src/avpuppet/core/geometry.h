// Small geometry on Shape68 and Box: bounds, overlap, normalised landmark error and the
// scale-and-translation fit that places a reference shape on observed points.
#pragma once

#include <span>

#include "avpuppet/core/types.h"

namespace avp {

// Tight axis-aligned bounds of the points.
Box BoundingBox(std::span<const Point2> points);
inline Box BoundingBox(const Shape68& shape) { return BoundingBox(shape.points); }

// Intersection over union of two boxes, 0 when either is empty.
double IntersectionOverUnion(const Box& a, const Box& b);

double Distance(Point2 a, Point2 b);

// Distance between the outer eye corners (points 36 and 45): the 300-W normaliser.
double InterocularDistance(const Shape68& shape);

// Mean point-to-point distance between two shapes, in pixels.
double MeanPointDistance(const Shape68& a, const Shape68& b);

// Mean point-to-point distance divided by the inter-ocular distance of `reference`
// (300-W normalised mean error). Requires InterocularDistance(reference) > 0.
double NormalisedMeanError(const Shape68& estimate, const Shape68& reference);

// The scale s and translation t that minimise sum_i |s * model_i + t - observed_i|^2 (no
// rotation). Used to place a model's mean shape, given in unit-box coordinates, on observed
// landmarks: the box the model would have been run from is then {t, s x s}.
struct ScaleTranslation {
  double scale = 1.0;
  Point2 translation;
};
ScaleTranslation FitScaleTranslation(std::span<const Point2> model,
                                     std::span<const Point2> observed);

// to = scale * R(roll) * from + (tx, ty), with R(roll) the rotation by `roll` radians in
// image axes (x right, y down): a positive roll turns the face clockwise on screen.
struct Similarity2 {
  double scale = 1.0;
  double roll = 0.0;
  double tx = 0.0;
  double ty = 0.0;

  Point2 Apply(Point2 from) const;
  Point2 Invert(Point2 to) const;
  friend bool operator==(const Similarity2&, const Similarity2&) = default;
};

// The similarity minimising sum_i |S(from_i) - to_i|^2 (Umeyama's closed form). The spans must
// have the same size, at least two points, and `from` must not be degenerate (all points equal);
// throws std::invalid_argument otherwise.
Similarity2 FitSimilarity(std::span<const Point2> from, std::span<const Point2> to);

// Whether a detector's box is on the face annotated by `truth`: its centre lies inside the
// landmarks' bounding box and its size is within a factor of two of that box's larger side.
// The matching rule of eval-landmarks and the detection tests.
bool BoxMatchesShape(const Box& box, const Shape68& truth);

// Maps a box by a scale-and-translation expressed relative to the box itself:
// centre += (dx, dy) * size, size *= scale (width and height separately).
struct BoxAdjustment {
  double dx = 0.0;       // centre shift, fraction of the box width
  double dy = 0.0;       // centre shift, fraction of the box height
  double scale_x = 1.0;  // width factor
  double scale_y = 1.0;  // height factor
};
Box AdjustBox(const Box& box, const BoxAdjustment& adjustment);

}  // namespace avp
