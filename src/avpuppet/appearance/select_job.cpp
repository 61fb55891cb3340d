#include "avpuppet/appearance/select_job.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "avpuppet/appearance/eyelids.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/tracking/track_video.h"
#include "avpuppet/video/image_io.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::appearance {
namespace {

namespace fs = std::filesystem;

// One tracked frame with a face: where it is and what it looks like.
struct FrameRecord {
  int input = 0;
  int frame = 0;
  double timestamp_s = 0.0;
  Shape68 shape;
  FaceFeatures features;
};

video::SourceOptions SourceFor(const std::string& path, double fps) {
  video::SourceOptions source;
  source.path = path;
  source.resample_fps = fps;
  if (std::string error = source.Check(); !error.empty()) throw std::invalid_argument(error);
  return source;
}

// The crop a person looks at: the region with context around it (1.6 x the feature crop), not
// mirrored, in colour.
cv::Mat ContextCrop(const Image& image, const Shape68& shape, Region region,
                    const FeatureOptions& features, int width) {
  RegionOptions o = features.For(region);
  const CropGeometry g = RegionGeometry(shape, region, o);
  const Point2 centre{g.origin.x + (g.axis_u.x * o.patch_width + g.axis_v.x * o.patch_height) / 2,
                      g.origin.y + (g.axis_u.y * o.patch_width + g.axis_v.y * o.patch_height) / 2};
  const double across = std::hypot(g.axis_u.x, g.axis_u.y);
  Point2 direction{g.axis_u.x / across, g.axis_u.y / across};
  if (region == Region::kEyeLeft) direction = {-direction.x, -direction.y};  // unmirror
  const double span = 1.6 * across * o.patch_width;  // image pixels across the context crop
  const int height = static_cast<int>(std::lround(width * double(o.patch_height) / o.patch_width));
  const double px = span / width;
  const cv::Point2d u{direction.x * px, direction.y * px}, v{-direction.y * px, direction.x * px};
  const cv::Point2d origin{centre.x - u.x * width / 2 - v.x * height / 2 + 0.5 * (u.x + v.x),
                           centre.y - u.y * width / 2 - v.y * height / 2 + 0.5 * (u.y + v.y)};
  const cv::Matx23d map(u.x, v.x, origin.x, u.y, v.y, origin.y);
  cv::Mat out;
  cv::warpAffine(video::AsMat(image), out, map, cv::Size(width, height),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT);
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  return out;
}

// Writes `image` as PNG at `path`; an error names `shown` (where the file will end up).
void WritePng(const fs::path& path, const cv::Mat& image, const fs::path& shown) {
  try {
    video::SaveImage(path, video::ToImage(image));
  } catch (const std::runtime_error&) {
    throw std::runtime_error("cannot write " + shown.string());
  }
}

// All crops on one page, in item order, each captioned with its id.
cv::Mat ContactSheet(const std::vector<std::pair<std::string, cv::Mat>>& crops) {
  constexpr int kCell = 160, kCaption = 18, kColumns = 8;
  int cell_height = 0;
  for (const auto& [id, crop] : crops)
    cell_height = std::max(cell_height, crop.rows * kCell / std::max(crop.cols, 1));
  const int rows = static_cast<int>((crops.size() + kColumns - 1) / kColumns);
  cv::Mat sheet(std::max(rows, 1) * (cell_height + kCaption), kColumns * kCell, CV_8UC3,
                cv::Scalar(32, 32, 32));
  for (std::size_t i = 0; i < crops.size(); ++i) {
    const int x = int(i % kColumns) * kCell, y = int(i / kColumns) * (cell_height + kCaption);
    cv::Mat scaled;
    const cv::Mat& crop = crops[i].second;
    cv::resize(crop, scaled, cv::Size(kCell, crop.rows * kCell / std::max(crop.cols, 1)), 0, 0,
               cv::INTER_AREA);
    scaled.copyTo(sheet(cv::Rect(x, y, scaled.cols, scaled.rows)));
    cv::putText(sheet, crops[i].first, {x + 4, y + cell_height + 13}, cv::FONT_HERSHEY_SIMPLEX,
                0.42, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  }
  return sheet;
}

constexpr const char* kRefusal =
    "a selection's annotations are a person's work, so choose a new folder";

}  // namespace

SelectJobResult SelectFramesForAnnotation(const std::vector<std::string>& inputs,
                                          tracking::FaceTracker& tracker, const fs::path& output,
                                          const SelectJobOptions& options) {
  // Refuses a used folder before the long tracking pass, not after it.
  StagingFolder folder(output, kRefusal);
  const fs::path& staging = folder.staging();
  const auto log = [&](const std::string& m) {
    if (options.log) options.log(m);
  };
  SelectJobResult result;
  std::vector<FrameRecord> frames;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    log("tracking " + inputs[i]);
    auto source = tracking::OpenSource(SourceFor(inputs[i], options.resample_fps), true);
    const std::string pass = InputPass("tracking", inputs[i], i, inputs.size());
    const int total = video::ExpectedFrames(source->Info());
    tracking::TrackSource(*source, tracker, [&](const Frame& frame, const TrackRecord& record) {
      ReportPass(options.progress, pass, frame.index + 1, total);
      ++result.frames;
      if (!record.success) return true;
      FrameRecord r{int(i), frame.index, frame.timestamp_s, record.landmarks,
                    ExtractFeatures(frame.image, record.landmarks, options.features)};
      for (int k = 0; k < kRegionCount; ++k)
        result.region_failures[std::size_t(k)] += !r.features.regions[std::size_t(k)].ok;
      frames.push_back(std::move(r));
      return true;
    });
  }
  result.frames_with_face = static_cast<int>(frames.size());
  if (frames.empty()) throw std::runtime_error("no face in any frame of the inputs");

  std::vector<Shape68> shapes;
  for (const FrameRecord& f : frames) shapes.push_back(f.shape);
  const Eyelids open = OpenEyeReference(shapes);

  // Per region: the frames that have its features, and the codewords' nearest frames.
  struct Chosen {
    Region region;
    int frame_record;
  };
  std::vector<Chosen> chosen;
  for (Region region : {Region::kEyeLeft, Region::kEyeRight, Region::kMouth}) {
    std::vector<std::vector<float>> features;
    std::vector<int> owner;
    for (std::size_t k = 0; k < frames.size(); ++k)
      if (frames[k].features[region].ok) {
        features.push_back(frames[k].features[region].coefficients);
        owner.push_back(int(k));
      }
    if (features.empty()) {
      log("no frame has a usable " + std::string(RegionName(region)) + " crop");
      continue;
    }
    SelectionOptions so;
    so.fraction = region == Region::kMouth ? options.mouth_fraction : options.eye_fraction;
    so.min_count = options.min_count;
    for (int index : SelectFrames(features, so))
      chosen.push_back({region, owner[std::size_t(index)]});
  }

  // The crops need the pixels again: decode once more (no tracking) and cut them as the frames
  // pass. Everything goes into a temporary folder that is renamed at the end.
  fs::create_directories(staging / "crops");
  Selection& selection = result.selection;
  selection.features = options.features;
  selection.inputs = inputs;
  selection.frames_considered = result.frames_with_face;
  std::map<std::pair<int, int>, std::vector<std::size_t>> wanted;  // (input, frame) -> chosen
  std::map<Region, int> counters;
  selection.items.resize(chosen.size());
  for (std::size_t c = 0; c < chosen.size(); ++c) {
    const FrameRecord& f = frames[std::size_t(chosen[c].frame_record)];
    SelectionItem& item = selection.items[c];
    item.region = chosen[c].region;
    char id[32];
    std::snprintf(id, sizeof id, "%s-%03d", std::string(RegionName(item.region)).c_str(),
                  ++counters[item.region]);
    item.id = id;
    item.input = inputs[std::size_t(f.input)];
    item.frame = f.frame;
    item.timestamp_s = f.timestamp_s;
    item.crop = "crops/" + item.id + ".png";
    item.coefficients = f.features[item.region].coefficients;
    if (item.region != Region::kMouth)
      item.landmark_eyelid =
          LandmarkClosure(EyeOpening(f.shape, item.region), open.*EyelidOf(item.region));
    wanted[{f.input, f.frame}].push_back(c);
  }
  std::vector<std::pair<std::string, cv::Mat>> sheet(chosen.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    auto source = tracking::OpenSource(SourceFor(inputs[i], options.resample_fps), true);
    const std::string pass = InputPass("cutting crops from", inputs[i], i, inputs.size());
    const int total = video::ExpectedFrames(source->Info());
    Frame frame;
    while (source->Read(&frame)) {
      ReportPass(options.progress, pass, frame.index + 1, total);
      const auto it = wanted.find({int(i), frame.index});
      if (it == wanted.end()) continue;
      for (std::size_t c : it->second) {
        const SelectionItem& item = selection.items[c];
        const FrameRecord& f = frames[std::size_t(chosen[c].frame_record)];
        cv::Mat crop =
            ContextCrop(frame.image, f.shape, item.region, options.features, options.crop_width);
        WritePng(staging / item.crop, crop, output / item.crop);
        sheet[c] = {item.id, std::move(crop)};
      }
    }
  }
  for (std::size_t c = 0; c < sheet.size(); ++c)
    if (sheet[c].second.empty())
      throw std::runtime_error(
          selection.items[c].input + ": frame " + std::to_string(selection.items[c].frame) +
          " was not decoded again; the video does not decode the same way twice");
  WritePng(staging / "contact_sheet.png", ContactSheet(sheet), output / "contact_sheet.png");
  WriteSelection(staging, &selection);
  Annotations annotations;
  annotations.selection_digest = selection.digest;
  for (const SelectionItem& item : selection.items)
    if (item.landmark_eyelid)
      annotations.labels[item.id] = {item.landmark_eyelid, std::nullopt, "landmarks"};
  WriteAnnotations(staging, selection, annotations);
  folder.Commit();
  return result;
}

}  // namespace avp::appearance
