// A CSV table's sidecar: a JSON file beside it, "<table>.json" ("clip.csv" -> "clip.csv.json"),
// that says what the table's cells cannot - each column's unit and, for a track, the video's
// frame size and frame rate and the camera a pose is to be computed with. A CSV reader (pandas,
// R) reads the table as before and never sees it; a program that wants the units reads them
// there by column name.
//
// The sidecar carries the table's digest (json_fields::Digest of its bytes), so that a table
// changed or replaced after its sidecar was written - edited and saved again, re-tracked by an
// older avpuppet, written by OpenFace under the same name, or left half-renamed by a crash - is
// not described by a sidecar that is no longer its own: ReadSidecar then says so and returns
// nothing.
//
// Writing: TableWithSidecar streams the table to a temporary name (core/atomic_file.h) and on
// Commit() renames the table first, then the sidecar, so that a sidecar never appears without its
// table; destroyed without Commit(), it leaves neither.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/json_fields.h"

namespace avp::io {

// "dir/clip.csv" -> "dir/clip.csv.json": the table's whole name, so that no other file of the
// folder ("clip.json", a speaker model named after the clip) is taken for it.
std::filesystem::path SidecarPath(const std::filesystem::path& table);

// One column of a table as its sidecar lists it.
struct ColumnDoc {
  std::string name;         // the header cell
  std::string unit;         // "px", "mm", "rad", "s", "SD", "0..1", "" (a label or a count)
  std::string description;  // what the value is, in a phrase
};

// The columns as a person reads them (a command's --help, docs/formats.md): a line per column,
// "name [unit] description", wrapped at `width` characters; a run of columns with the same unit
// and description (x_0 .. x_67) is one line, "x_0..x_67".
std::string DescribeColumns(std::span<const ColumnDoc> columns, std::size_t width = 100);

// A table streamed to disk with its sidecar.
class TableWithSidecar {
 public:
  // Creates the table's temporary file. Throws std::runtime_error naming `table` if it cannot.
  explicit TableWithSidecar(std::filesystem::path table);

  // Appends text to the table (the header line first, then rows, each ending in '\n').
  void Write(std::string_view text);

  // Writes the sidecar - `fields` (a JSON object: "format", "version" and what the table's kind
  // records) with "table" (the table's file name), "rows" (lines after the header), "digest"
  // and "columns" ([{name, unit, description}] in the table's order) added - then renames the
  // table and the sidecar into place. Throws std::runtime_error naming the file on any failure,
  // leaving no sidecar.
  void Commit(nlohmann::ordered_json fields, std::span<const ColumnDoc> columns);

  const std::filesystem::path& path() const { return table_.path(); }

 private:
  AtomicFileWriter table_;
  json_fields::DigestBuilder digest_;
  std::int64_t lines_ = 0;
};

// The sidecar of `table` if there is one, its "format" is `format` and its "version" at most
// `newest`, and it describes the table as it is now. No sidecar: nullopt. A sidecar of another
// table (its digest differs): nullopt, and `*notice` (if given) says so in one line.
// Throws std::runtime_error naming the sidecar for unreadable or invalid JSON or another format.
std::optional<nlohmann::json> ReadSidecar(const std::filesystem::path& table, const char* format,
                                          int newest, std::string* notice = nullptr);

}  // namespace avp::io
