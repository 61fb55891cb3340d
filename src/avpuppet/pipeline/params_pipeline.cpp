#include "avpuppet/pipeline/params_pipeline.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "avpuppet/appearance/mouth_interior.h"

namespace avp::pipeline {

namespace {

void CheckOrThrow(const ParamsOptions& options) {
  if (std::string error = options.Check(); !error.empty()) throw std::invalid_argument(error);
}

video::SourceOptions SourceFor(const std::string& path, const ParamsOptions& options) {
  video::SourceOptions source;
  source.path = path;
  source.resample_fps = options.resample_fps;
  if (std::string error = source.Check(); !error.empty()) throw std::invalid_argument(error);
  return source;
}

// The appearance maps' reading of one frame; a frame without a face reads nothing.
class FrameReader {
 public:
  explicit FrameReader(const appearance::AppearanceModel* model) {
    if (model) reader_.emplace(*model);
  }
  bool active() const { return reader_.has_value(); }
  appearance::AppearanceReading Read(const Frame& frame, const TrackRecord& record) {
    return reader_ && record.success ? reader_->Read(frame.image, record.landmarks)
                                     : appearance::AppearanceReading{};
  }
  std::string Notice() const {
    return reader_ && reader_->unreadable() > 0 ? reader_->Summary() : std::string();
  }

 private:
  std::optional<appearance::AppearanceReader> reader_;
};

// Whether the frame's mouth shows its inside (appearance/mouth_interior.h); NaN without a face.
double MouthInterior(const Frame& frame, const TrackRecord& record) {
  return record.success ? appearance::MouthInteriorShown(frame.image, record.landmarks)
                        : articulatory::ParamsRecord::kUnknown;
}

// A personal model with no annotation, named after the input.
articulatory::ArticulatoryModel CalibrateOn(const articulatory::LandmarkInput& input,
                                            const articulatory::PriorChoice& prior) {
  articulatory::TrainingOptions training;
  training.speaker = std::filesystem::path(input.name).stem().string();
  training.inputs = {input.name};
  return articulatory::CalibrateSpeaker(articulatory::SuccessfulShapes({input}), training, prior);
}

}  // namespace

std::string ParamsOptions::Check() const {
  if (!std::isfinite(resample_fps) || resample_fps < 0) return "resample fps must be >= 0";
  if (fit.iterations < 1) return "the fit needs at least one iteration";
  if (camera && !(camera->focal_px > 0)) return "the camera's focal length must be positive";
  if (image_size && (image_size->width <= 0 || image_size->height <= 0))
    return "the image size must be positive";
  return "";
}

io::TrackMetadata TrackMetadataFor(const std::string& name, const video::StreamInfo& stream,
                                   const std::vector<TrackRecord>& records) {
  io::TrackMetadata m;
  m.source = name;
  m.description = stream.description;
  m.width = stream.width;
  m.height = stream.height;
  m.fps = stream.output_fps;
  m.native_fps = stream.native_fps;
  const auto first =
      std::find_if(records.begin(), records.end(), [](const TrackRecord& r) { return r.success; });
  if (stream.width > 0 && stream.height > 0 && first != records.end()) {
    const articulatory::Camera camera =
        articulatory::VideoCamera({stream.width, stream.height}, &first->landmarks);
    m.camera =
        io::PinholeCamera{camera.focal_px, camera.cx, camera.cy, articulatory::VideoFocalRule()};
  }
  return m;
}

TrackedInput TrackInput(const std::string& path, const ParamsOptions& options,
                        tracking::FaceTracker* tracker, const tracking::FrameCallback& on_frame) {
  CheckOrThrow(options);
  tracking::TrackVideoOptions video;
  if (articulatory::ClassifyInput(path) == articulatory::InputKind::kVideo) {
    video.source = SourceFor(path, options);
    if (!tracker) throw std::invalid_argument("tracking " + path + " needs a face tracker");
  } else if (options.appearance) {
    throw std::invalid_argument("the appearance maps read the pixels: give the video, not " + path);
  }
  TrackedInput out;
  FrameReader reader(options.appearance);
  out.input = articulatory::LoadLandmarkInput(
      path, video, tracker, [&](const Frame& frame, const TrackRecord& record) {
        if (reader.active()) out.readings.push_back(reader.Read(frame, record));
        out.interior.push_back(MouthInterior(frame, record));
        return on_frame ? on_frame(frame, record) : true;
      });
  out.appearance_notice = reader.Notice();
  return out;
}

ParamsTrack FitInput(TrackedInput tracked, const ParamsOptions& options) {
  CheckOrThrow(options);
  ParamsTrack out;
  out.input = std::move(tracked.input);
  out.faces = std::count_if(out.input.records.begin(), out.input.records.end(),
                            [](const TrackRecord& r) { return r.success; });
  if (out.faces == 0) throw std::runtime_error("no face in any frame of " + out.input.name);
  if (options.model) {
    out.model = *options.model;
  } else {
    out.model = CalibrateOn(out.input, options.prior);
    out.calibrated = true;
  }
  const bool read = options.appearance != nullptr;
  if (read && tracked.readings.size() != out.input.records.size())
    throw std::invalid_argument("the appearance readings do not cover the frames of " +
                                out.input.name + " (TrackInput without the maps?)");
  out.camera = options.camera
                   ? articulatory::PoseCamera{*options.camera, articulatory::CameraOrigin::kGiven}
                   : articulatory::CameraFor(out.input, out.model, options.image_size);
  const articulatory::Camera& camera = out.camera.camera;
  out.track.reserve(out.input.records.size());
  for (std::size_t i = 0; i < out.input.records.size(); ++i) {
    out.track.push_back(articulatory::ComputeParams(out.model, out.input.records[i], camera,
                                                    options.fit,
                                                    read ? &tracked.readings[i] : nullptr));
    if (i < tracked.interior.size()) out.track.back().mouth_interior = tracked.interior[i];
  }
  out.appearance_notice = std::move(tracked.appearance_notice);
  return out;
}

ParamsTrack ParamsForInput(const std::string& path, const ParamsOptions& options,
                           tracking::FaceTracker* tracker,
                           const tracking::FrameCallback& on_frame) {
  return FitInput(TrackInput(path, options, tracker, on_frame), options);
}

namespace {

articulatory::ParamsMetadata Metadata(const std::string& source,
                                      const std::optional<video::StreamInfo>& stream,
                                      const articulatory::PoseCamera& camera,
                                      const articulatory::ArticulatoryModel& model,
                                      bool calibrated) {
  articulatory::ParamsMetadata m;
  m.source = source;
  if (stream && stream->width > 0 && stream->height > 0) {
    m.frame_size = articulatory::ImageSize{stream->width, stream->height};
    m.fps = stream->output_fps;
  }
  m.camera = camera.camera;
  m.camera_origin = articulatory::Describe(camera.origin);
  m.speaker = model.provenance.speaker;
  m.calibrated = calibrated;
  return m;
}

}  // namespace

articulatory::ParamsMetadata ParamsMetadataOf(const ParamsTrack& params) {
  return Metadata(params.input.name, params.input.stream, params.camera, params.model,
                  params.calibrated);
}

ParamsStream::ParamsStream(const std::string& path, const ParamsOptions& options,
                           tracking::FaceTracker& tracker, const SourceWrapper& wrap)
    : path_(path), options_(options), tracker_(&tracker) {
  CheckOrThrow(options_);
  if (!options_.model)
    throw std::invalid_argument("streaming parameters needs a speaker model: " + path);
  source_ = tracking::OpenSource(SourceFor(path, options_), true);
  if (wrap) source_ = wrap(std::move(source_));
}

ParamsStream::ParamsStream(const video::SourceOptions& source, std::string name,
                           const ParamsOptions& options, tracking::FaceTracker& tracker,
                           const SourceWrapper& wrap)
    : path_(std::move(name)), options_(options), tracker_(&tracker) {
  CheckOrThrow(options_);
  if (std::string error = source.Check(); !error.empty()) throw std::invalid_argument(error);
  source_ = tracking::OpenSource(source, true);
  if (wrap) source_ = wrap(std::move(source_));
}

ParamsStream::~ParamsStream() = default;

const video::StreamInfo& ParamsStream::Info() const { return source_->Info(); }

articulatory::ParamsMetadata ParamsStream::Metadata(const StreamSummary& summary) const {
  if (!options_.model) throw std::logic_error("ParamsStream::Metadata: no model");
  return pipeline::Metadata(path_, Info(), summary.camera, *options_.model, false);
}

StreamSummary ParamsStream::Run(const ParamsCallback& on_params) {
  const video::StreamInfo& info = Info();
  // As CameraFor: the focal length from the first face, unless the camera was given.
  std::optional<articulatory::Camera> camera = options_.camera;
  StreamSummary summary;
  summary.camera.origin = camera ? articulatory::CameraOrigin::kGiven
                                 : (options_.image_size ? articulatory::CameraOrigin::kImageSize
                                                        : articulatory::CameraOrigin::kVideo);
  const articulatory::ImageSize size =
      options_.image_size.value_or(articulatory::ImageSize{info.width, info.height});
  FrameReader reader(options_.appearance);
  tracking::TrackSource(
      *source_, *tracker_,
      [&](const Frame& frame, const TrackRecord& record) {
        if (!camera && record.success) camera = articulatory::VideoCamera(size, &record.landmarks);
        const appearance::AppearanceReading state = reader.Read(frame, record);
        articulatory::ParamsRecord params;
        if (options_.model) {
          params = articulatory::ComputeParams(*options_.model, record,
                                               camera.value_or(articulatory::Camera{}),
                                               options_.fit, reader.active() ? &state : nullptr);
        } else {  // no model yet (live's online calibration): the landmarks alone
          params.frame = record.frame;
          params.timestamp_s = record.timestamp_s;
          params.confidence = record.confidence;
          params.has_landmarks = record.success;
          if (record.success) params.landmarks = record.landmarks;
        }
        params.mouth_interior = MouthInterior(frame, record);
        ++summary.frames;
        summary.faces += record.success;
        summary.stopped = !on_params(frame, params);
        return !summary.stopped;
      },
      /*keep=*/false);
  summary.camera.camera = camera.value_or(articulatory::Camera{});
  summary.appearance_notice = reader.Notice();
  return summary;
}

}  // namespace avp::pipeline
