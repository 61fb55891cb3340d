// Whether a face's mouth shows its inside: the pixels between the inner lips that are not lip.
//
// Shut lips meet along a line; parted ones show the mouth's dark inside or the teeth between
// them. The tracked inner-lip points alone do not tell the two apart where it matters: on a
// pressed /b/ dlib's points stay a few pixels apart (GRID s1 bbaf2n: 2.6-2.8 px at the /b/ of
// "bin" against 0.9-1.5 px in the leading silence, the same as the open vowels' 2.7-3.3), while
// the pixels between them are lip-coloured at the /b/ and dark in the vowels.
//
// Over the middle three fifths of the mouth (between the inner corners 60 and 64), each image
// column from 2 px above the inner upper lip (60-61-62-63-64) to 2 px below the inner lower lip
// (60-67-66-65-64) counts its pixels darker than `dark_fraction` of the lips' own luminance (the
// mouth's inside) or brighter than `bright_fraction` of it and no redder than half the lips'
// red-over-blue (teeth). The lips' colour is the mean of three points across the upper lip's
// body (between 51 and 62) and three across the lower's (between 66 and 57). The result is those
// pixels per column: 0 for shut lips (bbaf2n: 0 in all its silence and /b/ frames), a pixel or
// more for an open mouth.
#pragma once

#include "avpuppet/core/types.h"

namespace avp::appearance {

struct MouthInteriorOptions {
  double dark_fraction = 0.55;
  double bright_fraction = 1.25;
  int margin_px = 2;
};

// Pixels per column as above; NaN when the mouth lies outside the image or is narrower than
// 3 px, or the image is not BGR.
double MouthInteriorShown(const Image& image, const Shape68& landmarks,
                          const MouthInteriorOptions& options = {});

}  // namespace avp::appearance
