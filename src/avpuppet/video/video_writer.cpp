#include "avpuppet/video/video_writer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "avpuppet/video/ffmpeg_encoder.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::video {
namespace fs = std::filesystem;

struct VideoWriter::Impl {
  fs::path path;
  int width = 0;
  int height = 0;
  std::unique_ptr<FfmpegEncoder> encoder;  // writes under a temporary name until Commit()
  Image padded;                            // odd sizes: the frame with its last row/column doubled
  bool committed = false;

  // x264's yuv420p needs even sizes; an odd frame gets its last column/row repeated.
  const Image& Even(const Image& image) {
    if (image.width() % 2 == 0 && image.height() % 2 == 0) return image;
    const int even_width = image.width() + image.width() % 2;
    const int even_height = image.height() + image.height() % 2;
    if (padded.empty()) padded = Image(even_width, even_height, 3);
    for (int y = 0; y < even_height; ++y) {
      const std::uint8_t* src = image.row(std::min(y, image.height() - 1));
      std::uint8_t* dst = padded.row(y);
      std::copy(src, src + image.stride(), dst);
      if (even_width != image.width())
        std::copy(src + image.stride() - 3, src + image.stride(), dst + image.stride());
    }
    return padded;
  }
};

VideoWriter::VideoWriter(fs::path path, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0 || !(fps > 0) || !std::isfinite(fps)) {
    throw std::runtime_error("invalid video size or frame rate for " + path.string());
  }
  impl_->path = std::move(path);
  impl_->width = width;
  impl_->height = height;
  EncoderOptions options;
  options.width = width + width % 2;
  options.height = height + height % 2;
  options.fps = fps;
  options.preset = "veryfast";  // overlays are for checking by eye: speed over size
  options.crf = 23;             // x264's default quality, as OpenCV's writer asked for
  impl_->encoder = std::make_unique<FfmpegEncoder>(impl_->path, options);
}

VideoWriter::~VideoWriter() = default;  // without Commit(), the encoder removes its file

void VideoWriter::Write(const Image& image) {
  if (impl_->committed) throw std::runtime_error("write after commit: " + impl_->path.string());
  if (image.width() != impl_->width || image.height() != impl_->height || image.channels() != 3) {
    std::ostringstream message;
    message << "frame " << image.width() << 'x' << image.height() << 'x' << image.channels()
            << " does not match video " << impl_->width << 'x' << impl_->height
            << "x3: " << impl_->path.string();
    throw std::runtime_error(message.str());
  }
  impl_->encoder->Write(impl_->Even(image));
}

void VideoWriter::Commit() {
  if (impl_->committed) return;
  impl_->committed = true;
  impl_->encoder->Commit();  // flushes x264, writes the MP4 index, renames into place
}

// ---------------------------------------------------------------------------------------------
// DrawTrackOverlay

namespace {

// cv drawing functions take fixed-point coordinates with this many fractional bits, which keeps
// landmarks at their sub-pixel positions instead of rounding them to the pixel grid.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;

cv::Point Fixed(Point2 p) {
  return {static_cast<int>(std::lround(p.x * kScale)), static_cast<int>(std::lround(p.y * kScale))};
}

struct Contour {
  int first;
  int last;
  bool closed;
};

constexpr std::array<Contour, 9> kContours = {{
    {landmark::kJawFirst, landmark::kJawLast, false},
    {landmark::kRightBrowFirst, landmark::kRightBrowLast, false},
    {landmark::kLeftBrowFirst, landmark::kLeftBrowLast, false},
    {landmark::kNoseRidgeFirst, landmark::kNoseRidgeLast, false},
    {landmark::kLowerNoseFirst, landmark::kLowerNoseLast, false},
    {landmark::kRightEyeFirst, landmark::kRightEyeLast, true},
    {landmark::kLeftEyeFirst, landmark::kLeftEyeLast, true},
    {landmark::kOuterLipFirst, landmark::kOuterLipLast, true},
    {landmark::kInnerLipFirst, landmark::kInnerLipLast, true},
}};

}  // namespace

Image DrawTrackOverlay(const Image& image, const TrackRecord& record) {
  cv::Mat canvas;
  if (image.channels() == 1) {
    cv::cvtColor(AsMat(image), canvas, cv::COLOR_GRAY2BGR);  // colours must stay visible
  } else {
    canvas = AsMat(image).clone();
  }
  if (canvas.empty()) return ToImage(canvas);

  // Line widths and text grow with the frame so overlays stay legible on 844x844 clips and
  // unobtrusive on 360x288 GRID frames.
  const int size = std::min(canvas.cols, canvas.rows);
  const int thickness = std::max(1, static_cast<int>(std::lround(size / 400.0)));
  const int radius = std::max(1, thickness + 1) * static_cast<int>(kScale);
  const double font_scale = std::max(0.4, size / 800.0);

  const cv::Scalar kBoxDetected(0, 200, 0), kBoxTracked(0, 200, 255), kLines(255, 200, 0),
      kPoints(0, 0, 255), kText(255, 255, 255), kNoFace(0, 0, 255);

  if (!record.face_box.Empty() && record.box_source != BoxSource::kNone) {
    const Box& b = record.face_box;
    cv::rectangle(canvas, Fixed({b.left, b.top}), Fixed({b.Right(), b.Bottom()}),
                  record.box_source == BoxSource::kDetected ? kBoxDetected : kBoxTracked, thickness,
                  cv::LINE_AA, kShift);
  }

  std::ostringstream label;
  label << "frame " << record.frame;
  if (record.success) {
    std::vector<cv::Point> polyline;
    for (const Contour& contour : kContours) {
      polyline.clear();
      for (int i = contour.first; i <= contour.last; ++i)
        polyline.push_back(Fixed(record.landmarks[i]));
      cv::polylines(canvas, polyline, contour.closed, kLines, thickness, cv::LINE_AA, kShift);
    }
    for (const Point2& p : record.landmarks.points) {
      cv::circle(canvas, Fixed(p), radius, kPoints, cv::FILLED, cv::LINE_AA, kShift);
    }
    label.setf(std::ios::fixed);
    label.precision(2);
    label << "  conf " << record.confidence;
  } else {
    label << "  no face";
  }
  int baseline = 0;
  const cv::Size text =
      cv::getTextSize(label.str(), cv::FONT_HERSHEY_SIMPLEX, font_scale, thickness, &baseline);
  const cv::Point origin(4 * thickness, 4 * thickness + text.height);
  // A dark band behind the text keeps it readable on bright backgrounds.
  cv::rectangle(canvas, origin + cv::Point(-2, baseline),
                origin + cv::Point(text.width + 2, -text.height - 2), cv::Scalar(0, 0, 0),
                cv::FILLED);
  cv::putText(canvas, label.str(), origin, cv::FONT_HERSHEY_SIMPLEX, font_scale,
              record.success ? kText : kNoFace, thickness, cv::LINE_AA);
  return ToImage(canvas);
}

}  // namespace avp::video
