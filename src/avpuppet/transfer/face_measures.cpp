#include "avpuppet/transfer/face_measures.h"

#include <cmath>

#include "avpuppet/appearance/eyelids.h"
#include "avpuppet/articulatory/articulatory_model.h"

namespace avp::transfer {

std::vector<FaceMeasures> MeasureFaces(const std::vector<articulatory::ParamsRecord>& track) {
  std::vector<FaceMeasures> out(track.size());
  std::vector<Shape68> heads(track.size());
  std::vector<Shape68> faces;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const articulatory::ParamsRecord& r = track[i];
    if (!r.success || !r.has_landmarks) continue;
    heads[i] = articulatory::ToHeadFrame(r.landmarks, r.head_to_image);
    faces.push_back(heads[i]);
    const Shape68& h = heads[i];
    FaceMeasures& m = out[i];
    m.face = true;
    m.opening = articulatory::InnerLipOpening(h);
    m.width = std::hypot(h[landmark::kLeftMouthCorner].x - h[landmark::kRightMouthCorner].x,
                         h[landmark::kLeftMouthCorner].y - h[landmark::kRightMouthCorner].y);
    m.jaw = h[landmark::kChin].y - h[landmark::kNasion].y;
    m.interior = r.mouth_interior;
    // Head-frame y runs down.
    m.corners = (h[landmark::kInnerUpperLipMiddle].y + h[landmark::kInnerLowerLipMiddle].y) / 2 -
                (h[landmark::kRightMouthCorner].y + h[landmark::kLeftMouthCorner].y) / 2;
    double brows = 0;
    for (int id = landmark::kRightBrowFirst; id <= landmark::kLeftBrowLast; ++id) brows += h[id].y;
    m.brows = (h[landmark::kRightEyeOuterCorner].y + h[landmark::kRightEyeInnerCorner].y +
               h[landmark::kLeftEyeInnerCorner].y + h[landmark::kLeftEyeOuterCorner].y) /
                  4 -
              brows / (landmark::kLeftBrowLast - landmark::kRightBrowFirst + 1);
  }
  if (faces.empty()) return out;
  // The open level of each eye from the clip's own frames (blinks barely move the median).
  const Eyelids open = appearance::OpenEyeReference(faces);
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (!out[i].face) continue;
    double closure = 0.0;
    for (const appearance::Region eye :
         {appearance::Region::kEyeLeft, appearance::Region::kEyeRight})
      closure += appearance::LandmarkClosure(appearance::EyeOpening(heads[i], eye),
                                             open.*appearance::EyelidOf(eye)) /
                 2;
    out[i].eyelid = closure;
  }
  return out;
}

}  // namespace avp::transfer
