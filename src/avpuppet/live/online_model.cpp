#include "avpuppet/live/online_model.h"

#include <utility>
#include <vector>

#include "avpuppet/articulatory/model_file.h"

namespace avp::live {
namespace {

// The face counts the first recalibrations come at; after the last, every kEvery faces.
constexpr long long kSchedule[] = {articulatory::kMinAdaptFrames, 25, 50, 100, 200, 400};
constexpr long long kEvery = 250;

std::vector<Shape68> Copy(const std::deque<Shape68>& faces) { return {faces.begin(), faces.end()}; }

}  // namespace

OnlineModel::OnlineModel(std::string speaker, articulatory::PriorChoice prior) : prior_(prior) {
  training_.speaker = std::move(speaker);
  training_.inputs = {"live"};
}

OnlineModel::~OnlineModel() {
  if (running_.valid()) running_.wait();
}

bool OnlineModel::Due() const {
  for (const long long n : kSchedule)
    if (added_ == n) return true;
  const long long last = std::end(kSchedule)[-1];
  return added_ > last && added_ - calibrated_at_ >= kEvery;
}

articulatory::ArticulatoryModel OnlineModel::Calibrate() const {
  return articulatory::CalibrateSpeaker(Copy(faces_), training_, prior_);
}

void OnlineModel::Add(const Shape68& landmarks) {
  faces_.push_back(landmarks);
  if (static_cast<int>(faces_.size()) > kMaxFaces) faces_.pop_front();
  ++added_;
  if (!Due() || running_.valid()) return;
  calibrated_at_ = added_;
  if (!model_) {  // the first, at once: until it there is nothing to fit with
    model_ = std::make_shared<const articulatory::ArticulatoryModel>(Calibrate());
    ++calibrations_;
    return;
  }
  running_ = std::async(std::launch::async, [this, shapes = Copy(faces_)] {
    return articulatory::CalibrateSpeaker(shapes, training_, prior_);
  });
}

std::shared_ptr<const articulatory::ArticulatoryModel> OnlineModel::Latest() {
  if (running_.valid() && running_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    model_ = std::make_shared<const articulatory::ArticulatoryModel>(running_.get());
    ++calibrations_;
  }
  return model_;
}

bool OnlineModel::Save(const std::filesystem::path& path) {
  if (running_.valid()) running_.wait();
  if (running_.valid()) running_.get();  // rethrows its failure; the final model replaces it
  if (static_cast<int>(faces_.size()) < articulatory::kMinAdaptFrames) return false;
  articulatory::SaveModel(path, Calibrate());
  return true;
}

}  // namespace avp::live
