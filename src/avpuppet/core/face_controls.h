// The face's controls that are not landmark shape: the eyelids and Badin's tongue parameters.
// One vocabulary from the appearance maps through the params table to the avatar.
//
// Tongue: Badin & Serrurier's parameters, in their SD-like units (about -3..3). JH is the jaw's
// share of the tongue's movement; TB, TD, TTV and TTH are the tongue's own shape on the jaw.
// In avpuppet JH is always jaw1 (the jaw comes from the landmarks), and the four others are what
// the mouth's appearance map predicts and a person labels: TongueShape holds those four, Tongue
// all five.
//
// Where code goes over the channels in order (CSV columns, a linear map's outputs), it uses the
// structs' kChannels: each member with its column name, in the files' order.
#pragma once

#include <array>

namespace avp {

// A member of `Controls` and its column name in params.csv, annotations.json and the maps.
template <class Controls>
struct Channel {
  double Controls::*member;
  const char* name;
};

// One number per eye, for the subject's own left and right eye (the left eye is on the image's
// right): a closure 0 open (as at rest) .. 1 closed, unless the field holding it says otherwise.
struct Eyelids {
  double left = 0.0;
  double right = 0.0;

  static const std::array<Channel<Eyelids>, 2> kChannels;  // eyelid_l, eyelid_r
  friend bool operator==(const Eyelids&, const Eyelids&) = default;
};

// TB tongue body front(+)/back(-), TD dorsum bunching(+)/flattening(-), TTV tip up(+)/down(-),
// TTH tip forward(+)/back(-): the tongue's own shape, without the jaw.
struct TongueShape {
  double tb = 0.0, td = 0.0, ttv = 0.0, tth = 0.0;

  static const std::array<Channel<TongueShape>, 4> kChannels;  // tongue_tb .. tongue_tth
  friend bool operator==(const TongueShape&, const TongueShape&) = default;
};

// All five parameters: JH jaw height, then the shape.
struct Tongue {
  double jh = 0.0, tb = 0.0, td = 0.0, ttv = 0.0, tth = 0.0;

  static constexpr Tongue Of(double jh, const TongueShape& s) {
    return {jh, s.tb, s.td, s.ttv, s.tth};
  }
  constexpr TongueShape Shape() const { return {tb, td, ttv, tth}; }

  static const std::array<Channel<Tongue>, 5> kChannels;  // tongue_jh .. tongue_tth
  friend bool operator==(const Tongue&, const Tongue&) = default;
};

inline constexpr std::array<Channel<Eyelids>, 2> Eyelids::kChannels = {{
    {&Eyelids::left, "eyelid_l"},
    {&Eyelids::right, "eyelid_r"},
}};

inline constexpr std::array<Channel<TongueShape>, 4> TongueShape::kChannels = {{
    {&TongueShape::tb, "tongue_tb"},
    {&TongueShape::td, "tongue_td"},
    {&TongueShape::ttv, "tongue_ttv"},
    {&TongueShape::tth, "tongue_tth"},
}};

inline constexpr std::array<Channel<Tongue>, 5> Tongue::kChannels = {{
    {&Tongue::jh, "tongue_jh"},
    {&Tongue::tb, "tongue_tb"},
    {&Tongue::td, "tongue_td"},
    {&Tongue::ttv, "tongue_ttv"},
    {&Tongue::tth, "tongue_tth"},
}};

}  // namespace avp
