#include "avpuppet/articulatory/calibration.h"

#include "avpuppet/appearance/eyelids.h"

#include <algorithm>
#include <stdexcept>
#include <system_error>

#include "avpuppet/io/landmark_csv.h"
#include "avpuppet/io/pts.h"

namespace avp::articulatory {
namespace fs = std::filesystem;

namespace {

bool HasExtension(const fs::path& path, std::string_view extension) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == extension;
}

std::vector<fs::path> PtsFiles(const fs::path& folder) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file() && HasExtension(it->path(), ".pts")) files.push_back(it->path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

InputKind ClassifyInput(const fs::path& path) {
  if (HasExtension(path, ".csv")) return InputKind::kLandmarkCsv;
  std::error_code ec;
  if (fs::is_directory(path, ec) && !PtsFiles(path).empty()) return InputKind::kPtsFolder;
  return InputKind::kVideo;
}

LandmarkInput LoadLandmarkInput(const std::string& path, const tracking::TrackVideoOptions& video,
                                tracking::FaceTracker* tracker,
                                const tracking::FrameCallback& on_frame) {
  LandmarkInput input;
  input.name = path;
  switch (ClassifyInput(path)) {
    case InputKind::kLandmarkCsv: {
      io::LandmarkTable table = io::ReadLandmarkTable(path);
      input.records = std::move(table.records);
      input.notice = std::move(table.notice);
      if (const std::optional<io::TrackMetadata>& m = table.metadata) {
        if (m->width > 0 && m->height > 0) {
          video::StreamInfo& stream = input.stream.emplace();
          stream.width = m->width;
          stream.height = m->height;
          stream.native_fps = m->native_fps;
          stream.output_fps = m->fps;
          stream.description = m->description;
        }
        if (m->camera) input.camera = Camera{m->camera->focal_px, m->camera->cx, m->camera->cy};
      }
      break;
    }
    case InputKind::kPtsFolder: {
      int index = 0;
      for (const fs::path& file : PtsFiles(path)) {
        TrackRecord& r = input.records.emplace_back();
        r.frame = index++;
        r.success = true;
        r.confidence = 1.0;
        r.landmarks = io::ReadPts(file);  // throws naming the file on a wrong point count
      }
      break;
    }
    case InputKind::kVideo: {
      tracking::TrackVideoOptions options = video;
      if (options.source.path.empty()) options.source.path = path;
      tracking::TrackVideoResult result;
      if (tracker) {
        auto source = tracking::OpenSource(options.source, options.prefetch);
        result = tracking::TrackSource(*source, *tracker, on_frame);
      } else {
        result = tracking::TrackVideo(options, on_frame);
      }
      input.records = std::move(result.records);
      input.stream = result.stream;
      break;
    }
  }
  return input;
}

std::vector<Shape68> SuccessfulShapes(const std::vector<LandmarkInput>& inputs) {
  std::vector<Shape68> shapes;
  for (const LandmarkInput& input : inputs)
    for (const TrackRecord& r : input.records)
      if (r.success) shapes.push_back(r.landmarks);
  return shapes;
}

const char* Describe(CameraOrigin origin) {
  switch (origin) {
    case CameraOrigin::kGiven:
      return "the camera given";
    case CameraOrigin::kImageSize:
      return "a video of the frame size given";
    case CameraOrigin::kSidecar:
      return "the camera the landmark table's sidecar records";
    case CameraOrigin::kVideo:
      return "the video's frame size";
    case CameraOrigin::kTrackMean:
      break;
  }
  return "no frame size: the principal point at the track's mean head position";
}

PoseCamera CameraFor(const LandmarkInput& input, const ArticulatoryModel& model,
                     std::optional<ImageSize> image_size) {
  const auto first = std::find_if(input.records.begin(), input.records.end(),
                                  [](const TrackRecord& r) { return r.success; });
  const Shape68* first_face = first == input.records.end() ? nullptr : &first->landmarks;
  if (image_size) return {VideoCamera(*image_size, first_face), CameraOrigin::kImageSize};
  if (input.camera) return {*input.camera, CameraOrigin::kSidecar};
  if (input.stream && input.stream->width > 0 && input.stream->height > 0)
    return {VideoCamera({input.stream->width, input.stream->height}, first_face),
            CameraOrigin::kVideo};
  Camera camera;
  double x = 0.0, y = 0.0;
  int n = 0;
  for (const TrackRecord& r : input.records) {
    if (!r.success) continue;
    const ArticulatoryFit fit = FitShape(model, r.landmarks, {.iterations = 1});
    x += fit.head_to_image.tx;
    y += fit.head_to_image.ty;
    ++n;
  }
  if (n > 0) {
    camera.cx = x / n;
    camera.cy = y / n;
  }
  if (first_face) camera = WithFocalForFace(camera, *first_face);
  return {camera, CameraOrigin::kTrackMean};
}

ParamsRecord ComputeParams(const ArticulatoryModel& model, const TrackRecord& record,
                           const Camera& camera, const FitOptions& options,
                           const appearance::AppearanceReading* image) {
  ParamsRecord out;
  out.frame = record.frame;
  out.timestamp_s = record.timestamp_s;
  out.confidence = record.confidence;
  out.success = record.success;
  if (!record.success) return out;
  const ArticulatoryFit fit = FitShape(model, record.landmarks, options);
  out.head_to_image = fit.head_to_image;
  out.parameters = fit.parameters;
  out.fit_error = fit.rms_error;
  out.has_landmarks = true;
  out.landmarks = record.landmarks;
  out.has_reconstruction = true;
  out.reconstruction = model.Reconstruct(fit.parameters, fit.rotation, fit.head_to_image);
  // The 3D pose from the face with speech taken out: the observed points moved by what the
  // speech parameters' loadings put on them (the head's own turn and nod stay in).
  Shape68 rigid = record.landmarks;
  const Shape68 at_rest = model.Reconstruct({}, fit.rotation, fit.head_to_image);
  for (int i = 0; i < kLandmarkCount; ++i) {
    rigid[i].x += at_rest[i].x - out.reconstruction[i].x;
    rigid[i].y += at_rest[i].y - out.reconstruction[i].y;
  }
  out.pose = FitHeadPose(rigid, camera).pose;
  if (image && image->eyes_measured) {
    out.eyelid = image->eyelid;
  } else {
    // The model's mean shape is the speaker's average face: its eyes are the open reference.
    Shape68 mean;
    for (int i = 0; i < kLandmarkCount; ++i) mean[i] = {model.mean[2 * i], model.mean[2 * i + 1]};
    using appearance::Region;
    out.eyelid = {
        appearance::LandmarkClosure(appearance::EyeOpening(record.landmarks, Region::kEyeLeft),
                                    appearance::EyeOpening(mean, Region::kEyeLeft)),
        appearance::LandmarkClosure(appearance::EyeOpening(record.landmarks, Region::kEyeRight),
                                    appearance::EyeOpening(mean, Region::kEyeRight))};
  }
  // JH is the jaw; the shape comes from the mouth's map, or rests without one.
  out.tongue = Tongue::Of(fit.parameters[kJaw1],
                          image && image->tongue_measured ? image->tongue : TongueShape{});
  return out;
}

std::string AppearanceSources(const appearance::AppearanceModel* appearance) {
  const bool eyes = appearance && appearance->eyelid, tongue = appearance && appearance->tongue;
  std::string text =
      eyes ? "eyelids from the eye appearance map" : "eyelids from the lid landmarks";
  text += tongue ? ", tongue from the mouth appearance map (tongue_jh = jaw1)"
                 : ", tongue follows the jaw only (tongue_jh = jaw1, the rest 0)";
  if (!appearance) text += " (no appearance model)";
  return text;
}

}  // namespace avp::articulatory
