// A small RAII layer over SQLite's C API: a connection, prepared statements with bound
// parameters, and a transaction that rolls back unless committed. Errors throw
// std::runtime_error with SQLite's message and the database's file name.
//
// Thread safety: none of its own; a Database and its Statements are used by one thread at a
// time (the experiment's ExperimentDb holds a mutex).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace avp::sql {

class Database {
 public:
  // Opens (creating if missing) the file; WAL journal, synchronous=FULL (a commit is on disk
  // before it returns), foreign keys on, a busy timeout for other processes (export).
  explicit Database(const std::filesystem::path& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs statements without results (schema, pragmas, BEGIN/COMMIT).
  void Execute(const std::string& sql);
  sqlite3* handle() const { return db_; }
  const std::string& name() const { return name_; }
  [[noreturn]] void Fail(std::string_view what) const;

 private:
  sqlite3* db_ = nullptr;
  std::string name_;
};

class Statement {
 public:
  Statement(Database& db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based, as in SQLite. Bind(i, std::nullopt) binds NULL.
  Statement& Bind(int i, std::int64_t value);
  Statement& Bind(int i, std::string_view value);
  Statement& Bind(int i, const std::string& value) { return Bind(i, std::string_view(value)); }
  Statement& Bind(int i, const std::optional<std::string>& value);
  Statement& Bind(int i, const std::optional<std::int64_t>& value);
  // Advances to the next row: true if there is one, false when done.
  bool Step();
  // Runs a statement without result rows to its end.
  void Run();
  // Clears bindings and rewinds, for reuse.
  void Reset();

  // Columns are 0-based, as in SQLite.
  bool IsNull(int column) const;
  std::int64_t Integer(int column) const;
  std::string Text(int column) const;
  std::optional<std::string> OptionalText(int column) const;
  std::optional<std::int64_t> OptionalInteger(int column) const;

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE (takes the write lock at once), ROLLBACK on destruction unless Commit().
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Database& db_;
  bool open_ = true;
};

}  // namespace avp::sql
