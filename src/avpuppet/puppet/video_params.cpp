#include "avpuppet/puppet/video_params.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace avp::puppet {

VideoParams ParamsForVideo(const std::string& path, const tracking::TrackVideoOptions& video,
                           tracking::FaceTracker& tracker,
                           const articulatory::ArticulatoryModel* model,
                           const appearance::AppearanceModel* appearance,
                           const tracking::FrameCallback& on_frame) {
  VideoParams out;
  std::optional<appearance::AppearanceReader> reader;
  if (appearance) reader.emplace(*appearance);
  std::vector<appearance::FaceState> states;
  out.input = articulatory::LoadLandmarkInput(
      path, video, &tracker, [&](const Frame& frame, const TrackRecord& r) {
        if (reader)
          states.push_back(r.success ? reader->Read(frame.image, r.landmarks)
                                     : appearance::FaceState{});
        return on_frame ? on_frame(frame, r) : true;
      });
  out.faces = std::count_if(out.input.records.begin(), out.input.records.end(),
                            [](const TrackRecord& r) { return r.success; });
  if (out.faces == 0) throw std::runtime_error("no face in any frame of " + path);
  if (model) {
    out.model = *model;
  } else {
    articulatory::TrainingOptions training;
    training.speaker = std::filesystem::path(path).stem().string();
    training.inputs = {path};
    out.model = articulatory::TrainModel(articulatory::SuccessfulShapes({out.input}), training);
    out.calibrated = true;
  }
  const articulatory::Camera camera = articulatory::CameraFor(out.input, out.model);
  out.track.reserve(out.input.records.size());
  for (std::size_t i = 0; i < out.input.records.size(); ++i)
    out.track.push_back(articulatory::ComputeParams(out.model, out.input.records[i], camera, {},
                                                    reader ? &states.at(i) : nullptr));
  if (reader && reader->unreadable() > 0) out.appearance_notice = reader->Summary();
  return out;
}

}  // namespace avp::puppet
