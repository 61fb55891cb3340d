// The batch's state database, OUT/batch.sqlite (SQLite, WAL; every change committed before the
// call returns): one row per item with its state (pending, running, done, failed), its error,
// attempts, wall and CPU time and the video time it covers. A batch run re-opens it: what is
// done stays done while its output is there and its command is the same; an item left running
// by a killed run goes back to pending; what failed stays failed unless retried.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/batch/plan.h"

namespace avp::sql {
class Database;
}

namespace avp::batch {

enum class ItemState { kPending, kRunning, kDone, kFailed };
const char* StateName(ItemState state);

// What an item's process took: wall and CPU seconds (its children included), peak memory.
struct Usage {
  double seconds = 0.0, cpu_seconds = 0.0;
  long max_rss_kb = 0;
};

struct ItemRow {
  std::string id, step, speaker, recording, labels;
  std::filesystem::path output;
  ItemState state = ItemState::kPending;
  std::string error;
  int attempts = 0;
  double seconds = 0.0, cpu_seconds = 0.0, video_seconds = 0.0;
  long max_rss_kb = 0;
};

class StateDb {
 public:
  explicit StateDb(const std::filesystem::path& file);
  ~StateDb();
  StateDb(const StateDb&) = delete;
  StateDb& operator=(const StateDb&) = delete;

  // Adds the items it does not hold (pending), and brings back to pending: those left running,
  // those done whose output is gone or whose command changed, and with `retry_failed` those
  // that failed. Returns how many of `items` are done already.
  int Sync(const std::vector<Item>& items, bool retry_failed);

  void SetRunning(const std::string& id);
  void SetPending(const std::string& id);
  void SetDone(const std::string& id, const Usage& usage);
  void SetFailed(const std::string& id, const std::string& error, const Usage& usage = {});
  void SetVideoSeconds(const std::string& id, double seconds);

  std::optional<ItemRow> Find(const std::string& id);
  std::vector<ItemRow> All();  // by id

 private:
  void SetState(const std::string& id, ItemState state, const std::string& error,
                const std::optional<Usage>& usage);
  std::unique_ptr<sql::Database> db_;
};

}  // namespace avp::batch
