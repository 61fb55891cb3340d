// Framing the avatar like the speaker's video (HAV and AAV stimuli that match): the avatar's
// outer eye corners are placed where the speaker's are on average, at the same distance apart,
// in a picture of the speaker video's size. The camera keeps its view direction and field of
// view; only its distance and its sideways / vertical offset change, once per job (the head's
// own motion then moves the avatar within the frame, as the speaker moves within theirs).
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/core/types.h"
#include "avpuppet/render/renderer.h"

namespace avp::puppet {

struct SpeakerFraming {
  int width = 0, height = 0;  // the speaker video's size, pixels
  Point2 eye_mid;             // median midpoint of the outer eye corners (landmarks 36, 45)
  double eye_distance = 0.0;  // median distance between them, pixels
};

// From a track's faces with landmarks (the video's pixels); nullopt without any.
std::optional<SpeakerFraming> FramingOfTrack(const std::vector<articulatory::ParamsRecord>& track,
                                             int width, int height);

// `camera` moved so that the world points `right_corner` (the subject's right outer eye corner,
// landmark 36) and `left_corner` (45) project where `framing` has the speaker's, in a picture
// `height` pixels high (of any width: the speaker's picture scaled by height / framing.height,
// centred across).
render::Camera FrameLike(const render::Camera& camera, const render::Vec3& right_corner,
                         const render::Vec3& left_corner, const SpeakerFraming& framing,
                         int height);

}  // namespace avp::puppet
