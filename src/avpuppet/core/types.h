// Core value types that flow between avpuppet's pipeline stages.
//
// These are the project's own types: no OpenCV, dlib or FFmpeg type appears here. Conversions
// to and from library types live in the interop headers of the stages that need them
// (video/opencv_interop.h, detection/dlib_interop.h).
//
// Conventions, everywhere in avpuppet:
//  - pixel coordinates are 0-based, x to the right, y down, (0, 0) the centre of the top-left
//    pixel (iBUG .pts files are 1-based and are converted on read/write);
//  - landmarks follow the iBUG 300-W 68-point scheme (see kLandmarkCount and the index ranges).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace avp {

struct Point2 {
  double x = 0.0;
  double y = 0.0;

  friend Point2 operator+(Point2 a, Point2 b) { return {a.x + b.x, a.y + b.y}; }
  friend Point2 operator-(Point2 a, Point2 b) { return {a.x - b.x, a.y - b.y}; }
  friend Point2 operator*(double s, Point2 a) { return {s * a.x, s * a.y}; }
  friend bool operator==(const Point2&, const Point2&) = default;
};

// An axis-aligned rectangle in pixels: [left, left + width) x [top, top + height).
struct Box {
  double left = 0.0;
  double top = 0.0;
  double width = 0.0;
  double height = 0.0;

  double Right() const { return left + width; }
  double Bottom() const { return top + height; }
  Point2 Center() const { return {left + 0.5 * width, top + 0.5 * height}; }
  double Area() const { return width > 0 && height > 0 ? width * height : 0.0; }
  bool Empty() const { return !(width > 0 && height > 0); }
  friend bool operator==(const Box&, const Box&) = default;
};

// The iBUG 300-W 68-point scheme (0-based indices).
inline constexpr int kLandmarkCount = 68;
namespace landmark {
inline constexpr int kJawFirst = 0, kJawLast = 16;
inline constexpr int kRightBrowFirst = 17, kRightBrowLast = 21;  // subject's right, image left
inline constexpr int kLeftBrowFirst = 22, kLeftBrowLast = 26;
inline constexpr int kNoseFirst = 27, kNoseLast = 35;
inline constexpr int kRightEyeFirst = 36, kRightEyeLast = 41;
inline constexpr int kLeftEyeFirst = 42, kLeftEyeLast = 47;
inline constexpr int kOuterLipFirst = 48, kOuterLipLast = 59;
inline constexpr int kInnerLipFirst = 60, kInnerLipLast = 67;
// Parts of the contours above (first..last inclusive).
inline constexpr int kNoseRidgeFirst = 27, kNoseRidgeLast = 30;          // nasion to tip
inline constexpr int kLowerNoseFirst = 31, kLowerNoseLast = 35;          // nostrils, right to left
inline constexpr int kOuterUpperLipFirst = 49, kOuterUpperLipLast = 53;  // between the corners
inline constexpr int kOuterLowerLipFirst = 55, kOuterLowerLipLast = 59;
inline constexpr int kInnerUpperLipFirst = 61, kInnerUpperLipLast = 63;  // right to left
inline constexpr int kInnerLowerLipFirst = 65, kInnerLowerLipLast = 67;  // left to right
// The lids between the eye corners: upper lids image left to right, lower lids right to left
// (first upper faces last lower).
inline constexpr int kRightUpperLidFirst = 37, kRightUpperLidLast = 38;
inline constexpr int kRightLowerLidFirst = 40, kRightLowerLidLast = 41;
inline constexpr int kLeftUpperLidFirst = 43, kLeftUpperLidLast = 44;
inline constexpr int kLeftLowerLidFirst = 46, kLeftLowerLidLast = 47;
// Single points. Outer eye corners: the 300-W normalisation distance.
inline constexpr int kChin = 8;     // menton, the jaw contour's middle
inline constexpr int kNasion = 27;  // top of the nose ridge, between the eyes
inline constexpr int kNoseTip = 30;
inline constexpr int kRightEyeOuterCorner = 36;
inline constexpr int kRightEyeInnerCorner = 39;
inline constexpr int kLeftEyeInnerCorner = 42;
inline constexpr int kLeftEyeOuterCorner = 45;
inline constexpr int kRightMouthCorner = 48;
inline constexpr int kUpperLipTop = 51;  // outer contour, middle
inline constexpr int kLeftMouthCorner = 54;
inline constexpr int kLowerLipBottom = 57;  // outer contour, middle
inline constexpr int kInnerRightCorner = 60;
inline constexpr int kInnerUpperLipMiddle = 62;
inline constexpr int kInnerLeftCorner = 64;
inline constexpr int kInnerLowerLipMiddle = 66;
// The inner lips' facing points {upper, lower}, right to left: their distances are the mouth
// opening.
inline constexpr std::array<std::array<int, 2>, 3> kInnerLipPairs = {
    {{61, 67}, {62, 66}, {63, 65}}};
}  // namespace landmark

// 68 landmarks of one face in image pixel coordinates.
struct Shape68 {
  std::array<Point2, kLandmarkCount> points{};

  Point2& operator[](int i) { return points[static_cast<std::size_t>(i)]; }
  const Point2& operator[](int i) const { return points[static_cast<std::size_t>(i)]; }
  friend bool operator==(const Shape68&, const Shape68&) = default;
};

// An 8-bit image, rows top to bottom, channels interleaved. Colour images are BGR (the order
// video decoders and OpenCV deliver), grey images have one channel.
class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels)
      : width_(width),
        height_(height),
        channels_(channels),
        pixels_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                static_cast<std::size_t>(channels)) {}

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  bool empty() const { return pixels_.empty(); }
  std::size_t stride() const {
    return static_cast<std::size_t>(width_) * static_cast<std::size_t>(channels_);
  }
  std::uint8_t* data() { return pixels_.data(); }
  const std::uint8_t* data() const { return pixels_.data(); }
  std::uint8_t* row(int y) { return pixels_.data() + static_cast<std::size_t>(y) * stride(); }
  const std::uint8_t* row(int y) const {
    return pixels_.data() + static_cast<std::size_t>(y) * stride();
  }

 private:
  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  std::vector<std::uint8_t> pixels_;
};

// One decoded video frame.
struct Frame {
  int index = 0;             // 0-based position in the (possibly resampled) output sequence
  double timestamp_s = 0.0;  // presentation time from the start of the stream, seconds
  Image image;               // BGR
};

// How a frame's face box was obtained.
enum class BoxSource : std::uint8_t {
  kNone = 0,      // no face
  kDetected = 1,  // a face detector ran on this frame
  kTracked = 2,   // derived from the previous frame's landmarks
};

// The per-frame output of tracking: one row of landmarks.csv.
struct TrackRecord {
  int frame = 0;
  double timestamp_s = 0.0;
  bool success = false;     // false: no face; landmarks are meaningless and never written
  double confidence = 0.0;  // in [0, 1]; see tracking/face_tracker.h for its meaning
  Box face_box;             // the box the landmark model was run from, image pixels
  BoxSource box_source = BoxSource::kNone;
  Shape68 landmarks;  // image pixels, 0-based
};

}  // namespace avp
