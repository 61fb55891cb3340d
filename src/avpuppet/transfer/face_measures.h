// What a lip-reader sees of a face, frame by frame, from its tracked landmarks: the measures the
// round trip (speaker -> avatar -> our tracker) compares. All are taken in the head frame (rigid
// motion removed, articulatory::ToHeadFrame), whose unit is a percent of the outer eye corner
// distance, so a speaker and an avatar of different sizes and framings compare directly.
//   opening  inner-lip opening (articulatory::InnerLipOpening: y(66)-y(62) and its neighbours)
//   width    mouth width, outer corners 48-54
//   jaw      jaw drop: the chin (8) below the nasion (27)
//   corners  lip-corner lift: the mouth corners (48, 54) above the middle of the inner lips (62,
//            66): up in a smile, down in a frown (and up a little as the lips part, whose middle
//            drops further than the corners)
//   brows    brow raise: the brows' points (17-26) above the eye corners (36, 39, 42, 45)
//   interior the pixels between the inner lips that show the mouth's inside or teeth, per column
//            (ParamsRecord::mouth_interior, appearance/mouth_interior.h): 0 for shut lips; NaN
//            where the frames were not read
//   eyelid   landmark eyelid closure of both eyes (appearance::LandmarkClosure against that face's
//            median opening in the clip: 0 open, 1 lid points together)
#pragma once

#include <vector>

#include "avpuppet/articulatory/params_table.h"

namespace avp::transfer {

struct FaceMeasures {
  bool face = false;  // the tracker found a face; the rest are 0 otherwise
  double opening = 0.0, width = 0.0, jaw = 0.0, corners = 0.0, brows = 0.0, eyelid = 0.0;
  double interior = 0.0;
};

// One per record, in order. The eyelid closure needs the clip's own open level, so it is measured
// over the whole track.
std::vector<FaceMeasures> MeasureFaces(const std::vector<articulatory::ParamsRecord>& track);

}  // namespace avp::transfer
