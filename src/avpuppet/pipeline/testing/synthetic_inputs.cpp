#include "avpuppet/pipeline/testing/synthetic_inputs.h"

#include <cstdio>

#include "avpuppet/core/geometry.h"
#include "avpuppet/io/landmark_csv.h"
#include "avpuppet/video/image_io.h"

namespace avp::pipeline::testing {
namespace {

int FrameCode(const Image& image) { return image.data()[0] + 256 * image.data()[1]; }
bool Faceless(const Image& image) { return image.data()[2] == 255; }

const Shape68& Observed(const SyntheticVideo& video, const Image& image) {
  return video.frames.at(static_cast<std::size_t>(FrameCode(image))).observed;
}

class KnownDetector : public detection::FaceDetector {
 public:
  explicit KnownDetector(const SyntheticVideo& video) : video_(&video) {}
  std::vector<detection::Detection> Detect(const Image& image) override {
    if (Faceless(image)) return {};
    return {{BoundingBox(Observed(*video_, image)), 1.0}};
  }

 private:
  const SyntheticVideo* video_;
};

class KnownLandmarks : public landmarks::LandmarkTracker {
 public:
  explicit KnownLandmarks(const SyntheticVideo& video) : video_(&video) {}
  Shape68 FitFromBox(const Image& image, const Box&) const override {
    return Observed(*video_, image);
  }
  Box BoxFromShape(const Shape68& shape) const override { return BoundingBox(shape); }

 private:
  const SyntheticVideo* video_;
};

class KnownVerifier : public detection::FaceVerifier {
 public:
  double Score(const Image& image, const Box&) override { return Faceless(image) ? -5.0 : 5.0; }
};

}  // namespace

std::filesystem::path WriteLandmarkCsv(const std::filesystem::path& path,
                                       const std::vector<SyntheticFrame>& frames) {
  io::LandmarkCsvWriter csv(path);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    TrackRecord r;
    r.frame = static_cast<int>(i);
    r.timestamp_s = static_cast<double>(i) / 25.0;
    r.success = true;
    r.confidence = 1.0;
    r.face_box = BoundingBox(frames[i].observed);
    r.landmarks = frames[i].observed;
    csv.Write(r);
  }
  csv.Commit();
  return path;
}

SyntheticVideo WriteSyntheticVideo(const std::filesystem::path& folder,
                                   std::vector<SyntheticFrame> frames, std::set<int> faceless) {
  SyntheticVideo video{std::move(frames), std::move(faceless), folder};
  std::filesystem::create_directories(folder);
  for (std::size_t i = 0; i < video.frames.size(); ++i) {
    Image image(160, 120, 3);
    image.data()[0] = static_cast<std::uint8_t>(i % 256);
    image.data()[1] = static_cast<std::uint8_t>(i / 256);
    image.data()[2] = video.faceless.count(static_cast<int>(i)) ? 255 : 0;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu.png", i);
    video::SaveImage(folder / name, image);
  }
  return video;
}

std::unique_ptr<tracking::FaceTracker> KnownTracker(const SyntheticVideo& video) {
  tracking::FaceTrackerOptions options;
  options.verify_interval = 1;
  return std::make_unique<tracking::FaceTracker>(options, std::make_unique<KnownDetector>(video),
                                                 std::make_unique<KnownLandmarks>(video),
                                                 std::make_unique<KnownVerifier>());
}

}  // namespace avp::pipeline::testing
