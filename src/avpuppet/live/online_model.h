// The speaker's articulatory model learnt while they speak: `avpuppet live` without --model.
// It starts from the generic prior (articulatory::CalibrateSpeaker adapts the built-in prior to
// the faces seen so far, as `params` does for a short clip) and is recalibrated on a thread of
// its own as faces arrive: after 5, 25, 50, 100, 200 and 400 faces, then every 250 (10 s at
// 25 fps), on the latest kMaxFaces faces at most, so that its memory and the time one
// recalibration takes stay bounded however long the session. Before the first 5 faces there is
// no model (the avatar stays neutral).
//
// Not thread-safe: one thread calls it (the recalibrations run on their own).
#pragma once

#include <deque>
#include <filesystem>
#include <future>
#include <memory>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/generic_prior.h"
#include "avpuppet/core/types.h"

namespace avp::live {

class OnlineModel {
 public:
  static constexpr int kMaxFaces = 3000;  // 2 minutes at 25 fps

  // `speaker` names the model (its provenance); `prior` as params' --model generic / --no-prior.
  explicit OnlineModel(std::string speaker, articulatory::PriorChoice prior = {});
  ~OnlineModel();  // waits for a recalibration still running
  OnlineModel(const OnlineModel&) = delete;
  OnlineModel& operator=(const OnlineModel&) = delete;

  // A face's tracked landmarks (image pixels). Starts a recalibration when one is due and none
  // is running; the first (5 faces) is made at once.
  void Add(const Shape68& landmarks);
  // The newest model made so far (null before the first), collecting a finished recalibration.
  std::shared_ptr<const articulatory::ArticulatoryModel> Latest();
  // Faces added, and models made.
  long long faces() const { return added_; }
  int calibrations() const { return calibrations_; }

  // Waits for a recalibration still running, then makes the model of every face kept (if
  // there are enough) and writes it to `path` atomically. Returns false, writing nothing, with
  // fewer than 5 faces.
  bool Save(const std::filesystem::path& path);

 private:
  bool Due() const;
  articulatory::ArticulatoryModel Calibrate() const;

  articulatory::TrainingOptions training_;
  articulatory::PriorChoice prior_;
  std::deque<Shape68> faces_;
  long long added_ = 0;
  long long calibrated_at_ = 0;  // faces added when the last recalibration started
  int calibrations_ = 0;
  std::shared_ptr<const articulatory::ArticulatoryModel> model_;
  std::future<articulatory::ArticulatoryModel> running_;
};

}  // namespace avp::live
