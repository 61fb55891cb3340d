// What a lip-reader sees of a face, frame by frame, from its tracked landmarks: the measures the
// round trip (speaker -> avatar -> our tracker) compares. All are taken in the head frame (rigid
// motion removed, articulatory::ToHeadFrame), whose unit is a percent of the outer eye corner
// distance, so a speaker and an avatar of different sizes and framings compare directly.
//   opening  inner-lip opening (articulatory::InnerLipOpening: y(66)-y(62) and its neighbours)
//   width    mouth width, outer corners 48-54
//   jaw      jaw drop: the chin (8) below the nasion (27)
//   eyelid   landmark eyelid closure of both eyes (appearance::LandmarkClosure against that face's
//            median opening in the clip: 0 open, 1 lid points together)
#pragma once

#include <vector>

#include "avpuppet/articulatory/params_table.h"

namespace avp::transfer {

struct FaceMeasures {
  bool face = false;  // the tracker found a face; the rest are 0 otherwise
  double opening = 0.0, width = 0.0, jaw = 0.0, eyelid = 0.0;
};

// One per record, in order. The eyelid closure needs the clip's own open level, so it is measured
// over the whole track.
std::vector<FaceMeasures> MeasureFaces(const std::vector<articulatory::ParamsRecord>& track);

}  // namespace avp::transfer
