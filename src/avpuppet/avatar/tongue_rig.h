// The scale of Badin's tongue parameters (core/face_controls.h) on an avatar: the same for every
// avatar's tongue rig, the built-in head's (head.cpp) and a glTF avatar's (gltf_avatar.cpp), so
// that one parameter track moves either tongue alike. Millimetres per unit of a parameter.
#pragma once

namespace avp::avatar::tongue_rig {

inline constexpr double kBodyMmPerTb = 3.5;    // the body forward (+) / back, at its middle
inline constexpr double kDorsumMmPerTd = 3.0;  // the dorsum up, at its middle
inline constexpr double kTipMmPerTt = 3.0;     // the tip up (TTV) / forward (TTH)
// The share of the jaw's movement the tongue follows: kJawShare + kJawSharePerJh * JH.
inline constexpr double kJawShare = 0.9, kJawSharePerJh = 0.1;

}  // namespace avp::avatar::tongue_rig
