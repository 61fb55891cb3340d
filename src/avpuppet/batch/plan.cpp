#include "avpuppet/batch/plan.h"

#include <algorithm>
#include <charconv>
#include <set>
#include <stdexcept>

namespace avp::batch {
namespace fs = std::filesystem;

namespace {

constexpr const char* kStepOrder[] = {"track", "params", "puppet"};

int ParsePositive(std::string_view text) {
  int value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || value < 1) return 0;
  return value;
}

bool Has(const std::vector<StepName>& steps, const char* step) {
  return std::find(steps.begin(), steps.end(), step) != steps.end();
}

}  // namespace

Shard ParseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  Shard shard;
  if (slash != std::string::npos) {
    shard.k = ParsePositive(std::string_view(text).substr(0, slash));
    shard.n = ParsePositive(std::string_view(text).substr(slash + 1));
  }
  if (slash == std::string::npos || shard.k < 1 || shard.n < 1 || shard.k > shard.n)
    throw std::invalid_argument("--shard '" + text + "': expected K/N with 1 <= K <= N, e.g. 3/10");
  return shard;
}

std::vector<StepName> ParseSteps(const std::string& text) {
  std::set<std::string> asked;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string step = text.substr(start, comma - start);
    if (std::find(std::begin(kStepOrder), std::end(kStepOrder), step) == std::end(kStepOrder))
      throw std::invalid_argument("--steps: unknown step '" + step +
                                  "' (the steps: track, params, puppet)");
    if (!asked.insert(step).second)
      throw std::invalid_argument("--steps: '" + step + "' is given twice");
    start = comma + 1;
  }
  std::vector<StepName> steps;
  for (const char* step : kStepOrder)
    if (asked.count(step)) steps.push_back(step);
  return steps;
}

std::vector<Item> PlanBatch(const Manifest& manifest, const PlanOptions& options) {
  const bool track = Has(options.steps, "track");
  const bool params = Has(options.steps, "params");
  const bool puppet = Has(options.steps, "puppet");
  const bool model = params || puppet;
  const auto extra = [&](const char* step) {
    const auto it = options.step_args.find(step);
    return it == options.step_args.end() ? std::vector<std::string>{} : it->second;
  };
  const auto with = [](std::vector<std::string> args, const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };

  // This shard's recordings: whole speakers when the model is made, else single recordings.
  std::vector<std::string> keys;
  for (const Recording& r : manifest.recordings) keys.push_back(model ? r.speaker : r.name);
  std::vector<std::string> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::set<std::string> mine;
  for (std::size_t i = 0; i < sorted.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(options.shard.n)) == options.shard.k - 1)
      mine.insert(sorted[i]);

  std::vector<Item> items;
  std::vector<std::string> speakers;  // in first-seen order
  std::map<std::string, std::vector<const Recording*>> by_speaker;
  for (std::size_t i = 0; i < manifest.recordings.size(); ++i) {
    const Recording& r = manifest.recordings[i];
    if (!mine.count(keys[i])) continue;
    if (!by_speaker.count(r.speaker)) speakers.push_back(r.speaker);
    by_speaker[r.speaker].push_back(&r);
  }
  const auto labels_of = [](const Recording& r) {
    std::string out;
    for (const auto& [column, value] : r.labels)
      out += (out.empty() ? "" : ";") + column + "=" + value;
    return out;
  };
  const auto track_csv = [&](const Recording& r) {
    return options.out / "track" / (r.name + ".csv");
  };
  const auto model_file = [&](const std::string& speaker) {
    return options.out / "models" / (FileNameOf(speaker) + ".json");
  };
  std::map<std::string, std::string> model_names;  // file name -> speaker
  for (const std::string& speaker : speakers) {
    const auto [other, fresh] = model_names.emplace(FileNameOf(speaker), speaker);
    if (!fresh && model)
      throw std::invalid_argument("speakers '" + other->second + "' and '" + speaker +
                                  "' would share the model file " + FileNameOf(speaker) +
                                  ".json: rename one");
    const std::vector<const Recording*>& recordings = by_speaker[speaker];
    if (track) {
      for (const Recording* r : recordings) {
        Item item{"track/" + r->name, "track", speaker, r->name, track_csv(*r)};
        item.args =
            with({"track", r->path.string(), "-o", item.output.string(), "-q"}, extra("track"));
        item.videos = {r->path};
        item.labels = labels_of(*r);
        items.push_back(std::move(item));
      }
    }
    if (!model) continue;
    Item m{"model/" + FileNameOf(speaker), "model", speaker, "", model_file(speaker)};
    m.args = {"train-model"};
    for (const Recording* r : recordings) {
      m.args.push_back(track ? track_csv(*r).string() : r->path.string());
      if (track) m.after.push_back("track/" + r->name);
      m.videos.push_back(r->path);
    }
    m.args =
        with(with(m.args, {"-o", m.output.string(), "--speaker", speaker, "-q"}), extra("model"));
    items.push_back(std::move(m));
    const std::string model_id = items.back().id;
    for (const Recording* r : recordings) {
      if (params) {
        Item item{"params/" + r->name, "params", speaker, r->name,
                  options.out / "params" / (r->name + ".csv")};
        item.args = with({"params", track ? track_csv(*r).string() : r->path.string(), "--model",
                          model_file(speaker).string(), "-o", item.output.string(), "-q"},
                         extra("params"));
        item.after = {model_id};
        if (track) item.after.push_back("track/" + r->name);
        item.videos = {r->path};
        item.labels = labels_of(*r);
        items.push_back(std::move(item));
      }
      if (puppet) {
        Item item{"puppet/" + r->name, "puppet", speaker, r->name,
                  options.out / "puppet" / (r->name + ".mp4")};
        item.args = with({"puppet", r->path.string(), "--model", model_file(speaker).string(), "-o",
                          item.output.string(), "-q"},
                         extra("puppet"));
        item.after = {model_id};
        item.videos = {r->path};
        item.labels = labels_of(*r);
        items.push_back(std::move(item));
      }
    }
  }
  return items;
}

}  // namespace avp::batch
