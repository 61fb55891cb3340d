#include "avpuppet/batch/state_db.h"

#include <cmath>
#include <stdexcept>

#include "avpuppet/sql/sqlite.h"

namespace avp::batch {
namespace fs = std::filesystem;

namespace {

// Times are kept in integer milliseconds (the SQL layer binds integers and text).
std::int64_t Ms(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e3)); }

ItemState StateOf(const std::string& name) {
  if (name == "pending") return ItemState::kPending;
  if (name == "running") return ItemState::kRunning;
  if (name == "done") return ItemState::kDone;
  if (name == "failed") return ItemState::kFailed;
  throw std::runtime_error("batch state database: unknown state '" + name + "'");
}

std::string CommandOf(const Item& item) {
  std::string out;
  for (const std::string& a : item.args) out += (out.empty() ? "" : "\x1f") + a;
  return out;
}

}  // namespace

const char* StateName(ItemState state) {
  switch (state) {
    case ItemState::kPending:
      return "pending";
    case ItemState::kRunning:
      return "running";
    case ItemState::kDone:
      return "done";
    case ItemState::kFailed:
      return "failed";
  }
  return "pending";
}

StateDb::StateDb(const fs::path& file) : db_(std::make_unique<sql::Database>(file)) {
  db_->Execute(
      "CREATE TABLE IF NOT EXISTS items ("
      " id TEXT PRIMARY KEY, step TEXT NOT NULL, speaker TEXT NOT NULL, recording TEXT NOT NULL,"
      " labels TEXT NOT NULL, output TEXT NOT NULL, command TEXT NOT NULL,"
      " state TEXT NOT NULL CHECK (state IN ('pending', 'running', 'done', 'failed')),"
      " error TEXT NOT NULL DEFAULT '', attempts INTEGER NOT NULL DEFAULT 0,"
      " wall_ms INTEGER NOT NULL DEFAULT 0, cpu_ms INTEGER NOT NULL DEFAULT 0,"
      " max_rss_kb INTEGER NOT NULL DEFAULT 0,"
      " video_ms INTEGER NOT NULL DEFAULT -1)");
}

StateDb::~StateDb() = default;

int StateDb::Sync(const std::vector<Item>& items, bool retry_failed) {
  sql::Transaction transaction(*db_);
  sql::Statement find(*db_, "SELECT state, command FROM items WHERE id = ?");
  sql::Statement insert(*db_,
                        "INSERT INTO items (id, step, speaker, recording, labels, output, command,"
                        " state) VALUES (?, ?, ?, ?, ?, ?, ?, 'pending')");
  sql::Statement reset(*db_,
                       "UPDATE items SET state = 'pending', error = '', command = ?, output = ?,"
                       " labels = ? WHERE id = ?");
  int done = 0;
  for (const Item& item : items) {
    const std::string command = CommandOf(item);
    find.Reset();
    find.Bind(1, item.id);
    if (!find.Step()) {
      insert.Reset();
      insert.Bind(1, item.id)
          .Bind(2, item.step)
          .Bind(3, item.speaker)
          .Bind(4, item.recording)
          .Bind(5, item.labels)
          .Bind(6, item.output.string())
          .Bind(7, command);
      insert.Run();
      continue;
    }
    const ItemState state = StateOf(find.Text(0));
    const bool same = find.Text(1) == command;
    std::error_code ec;
    bool again = !same || state == ItemState::kRunning ||
                 (state == ItemState::kFailed && retry_failed) ||
                 (state == ItemState::kDone && !fs::exists(item.output, ec));
    if (!again) {
      done += state == ItemState::kDone;
      continue;
    }
    reset.Reset();
    reset.Bind(1, command).Bind(2, item.output.string()).Bind(3, item.labels).Bind(4, item.id);
    reset.Run();
  }
  transaction.Commit();
  return done;
}

void StateDb::SetState(const std::string& id, ItemState state, const std::string& error,
                       const std::optional<Usage>& usage) {
  sql::Statement update(*db_,
                        "UPDATE items SET state = ?, error = ?, attempts = attempts + ?,"
                        " wall_ms = COALESCE(?, wall_ms), cpu_ms = COALESCE(?, cpu_ms),"
                        " max_rss_kb = COALESCE(?, max_rss_kb) WHERE id = ?");
  const auto maybe = [&](auto value) {
    return usage ? std::optional<std::int64_t>(value) : std::nullopt;
  };
  update.Bind(1, std::string(StateName(state)))
      .Bind(2, error)
      .Bind(3, std::int64_t{state == ItemState::kRunning ? 1 : 0})
      .Bind(4, maybe(usage ? Ms(usage->seconds) : 0))
      .Bind(5, maybe(usage ? Ms(usage->cpu_seconds) : 0))
      .Bind(6, maybe(usage ? std::int64_t{usage->max_rss_kb} : 0))
      .Bind(7, id);
  update.Run();
}

void StateDb::SetRunning(const std::string& id) {
  SetState(id, ItemState::kRunning, "", std::nullopt);
}
void StateDb::SetPending(const std::string& id) {
  SetState(id, ItemState::kPending, "", std::nullopt);
}
void StateDb::SetDone(const std::string& id, const Usage& usage) {
  SetState(id, ItemState::kDone, "", usage);
}
void StateDb::SetFailed(const std::string& id, const std::string& error, const Usage& usage) {
  SetState(id, ItemState::kFailed, error, usage);
}

void StateDb::SetVideoSeconds(const std::string& id, double seconds) {
  sql::Statement update(*db_, "UPDATE items SET video_ms = ? WHERE id = ?");
  update.Bind(1, Ms(seconds)).Bind(2, id);
  update.Run();
}

namespace {
constexpr const char* kColumns =
    "SELECT id, step, speaker, recording, labels, output, state, error, attempts, wall_ms,"
    " cpu_ms, video_ms, max_rss_kb FROM items";

ItemRow RowOf(const sql::Statement& s) {
  ItemRow row;
  row.id = s.Text(0);
  row.step = s.Text(1);
  row.speaker = s.Text(2);
  row.recording = s.Text(3);
  row.labels = s.Text(4);
  row.output = s.Text(5);
  row.state = StateOf(s.Text(6));
  row.error = s.Text(7);
  row.attempts = static_cast<int>(s.Integer(8));
  row.seconds = s.Integer(9) / 1e3;
  row.cpu_seconds = s.Integer(10) / 1e3;
  row.video_seconds = s.Integer(11) < 0 ? 0.0 : s.Integer(11) / 1e3;
  row.max_rss_kb = static_cast<long>(s.Integer(12));
  return row;
}
}  // namespace

std::optional<ItemRow> StateDb::Find(const std::string& id) {
  sql::Statement s(*db_, std::string(kColumns) + " WHERE id = ?");
  s.Bind(1, id);
  if (!s.Step()) return std::nullopt;
  return RowOf(s);
}

std::vector<ItemRow> StateDb::All() {
  sql::Statement s(*db_, std::string(kColumns) + " ORDER BY id");
  std::vector<ItemRow> rows;
  while (s.Step()) rows.push_back(RowOf(s));
  return rows;
}

}  // namespace avp::batch
