// Outputs appear complete or not at all: every file avpuppet writes goes to a temporary name in
// the same folder first and is renamed into place once it is whole, so a crash, an error or
// Ctrl-C never leaves a half-written table or video under the final name.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace avp {

// "dir/out.mp4" -> "dir/out.partial-<pid>.mp4". The extension stays last because FFmpeg and
// OpenCV's imgcodecs choose the container/format from it; the pid keeps two processes apart.
// Every writer asks for its temporary name here, so this also removes the stale temporaries of
// the same output that a process killed before it could clean up left ("out.partial-<pid>.mp4"
// of a pid that no longer runs; those of running processes are theirs). The name is also recorded
// (temporaries.h), so that a signal that ends the process removes the file, until CommitPartial or
// DiscardPartial.
std::filesystem::path PartialPath(const std::filesystem::path& path);

// Removes a temporary of PartialPath's (if it exists) and forgets it.
void DiscardPartial(const std::filesystem::path& partial);

// Renames `partial` to `path`; on failure removes `partial` and throws std::runtime_error
// naming `path`.
void CommitPartial(const std::filesystem::path& partial, const std::filesystem::path& path);

// Writes `text` to PartialPath(path), then commits it. Throws std::runtime_error naming the
// file on any failure, leaving neither file behind.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view text);

// A file written in pieces that appears under its final name only on Commit(). Destroyed
// without Commit() (an error, an exception, a stop), it removes its temporary file.
class AtomicFileWriter {
 public:
  // Creates PartialPath(path). Throws std::runtime_error naming `path` if it cannot.
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  // Throws std::runtime_error on a write error, std::logic_error after Commit().
  void Write(std::string_view text);
  // Flushes, closes and renames into place. Throws on I/O failure (and removes the partial).
  void Commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  void Abandon();

  std::filesystem::path path_;
  std::filesystem::path partial_;
  std::FILE* file_ = nullptr;
};

// Throws std::runtime_error "<path> already exists and is not empty; <refusal>" unless `path`
// is free for a folder of results: absent, or an empty folder.
void CheckFolderFree(const std::filesystem::path& path, const std::string& refusal);

// A folder of outputs that appears complete or not at all: built under
// "<path>.partial-<pid>" beside it and renamed to `path` on Commit(); "out/" names the folder
// "out". Destroyed without Commit(), it removes the staging folder, which is also recorded for
// a signal that ends the process to remove (temporaries.h). A folder of results may be
// a person's work, so `path` must be free (CheckFolderFree).
class StagingFolder {
 public:
  // Throws what CheckFolderFree throws, or std::runtime_error naming `path` if the staging
  // folder cannot be made.
  StagingFolder(std::filesystem::path path, const std::string& refusal);
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  // Where to write the files meanwhile.
  const std::filesystem::path& staging() const { return staging_; }
  // Renames the staging folder to `path` (checking again that `path` is free). Throws
  // std::runtime_error naming `path`, and removes the staging folder, on failure.
  void Commit();

 private:
  void Discard();

  std::filesystem::path path_;
  std::filesystem::path staging_;
  std::string refusal_;
  bool committed_ = false;
};

}  // namespace avp
