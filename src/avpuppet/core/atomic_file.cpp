#include "avpuppet/core/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "avpuppet/core/temporaries.h"

namespace avp {

namespace fs = std::filesystem;

namespace {

// Removes `path`'s temporaries of processes that no longer run.
void RemoveStalePartials(const fs::path& path) {
  const std::string prefix = path.stem().string() + ".partial-";
  const std::string extension = path.extension().string();
  std::error_code error;
  fs::directory_iterator entries(path.parent_path().empty() ? fs::path(".") : path.parent_path(),
                                 error);
  if (error) return;
  for (const fs::directory_entry& entry : entries) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + extension.size() || !name.starts_with(prefix) ||
        !name.ends_with(extension))
      continue;
    const std::string_view digits(name.data() + prefix.size(),
                                  name.size() - prefix.size() - extension.size());
    long pid = 0;
    const auto [end, parsed] = std::from_chars(digits.data(), digits.data() + digits.size(), pid);
    if (parsed != std::errc() || end != digits.data() + digits.size() || pid <= 0 ||
        pid == ::getpid())
      continue;
    if (::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove(entry.path(), ignored);
    }
  }
}

}  // namespace

fs::path PartialPath(const fs::path& path) {
  RemoveStalePartials(path);
  fs::path name = path.stem();
  name += ".partial-" + std::to_string(::getpid());
  name += path.extension();
  fs::path partial = path.parent_path() / name;
  RegisterTemporary(partial);
  return partial;
}

void DiscardPartial(const fs::path& partial) {
  std::error_code ignored;
  fs::remove(partial, ignored);
  UnregisterTemporary(partial);
}

void CommitPartial(const fs::path& partial, const fs::path& path) {
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) {
    DiscardPartial(partial);
    throw std::runtime_error(path.string() + ": cannot rename temporary file: " + ec.message());
  }
  UnregisterTemporary(partial);
}

void WriteFileAtomically(const fs::path& path, std::string_view text) {
  const fs::path partial = PartialPath(path);
  std::FILE* file = std::fopen(partial.c_str(), "wb");
  if (!file) {
    UnregisterTemporary(partial);
    throw std::runtime_error(path.string() + ": cannot create " + partial.string());
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    DiscardPartial(partial);
    throw std::runtime_error(path.string() + ": write error");
  }
  CommitPartial(partial, path);
}

AtomicFileWriter::AtomicFileWriter(fs::path path)
    : path_(std::move(path)), partial_(PartialPath(path_)) {
  file_ = std::fopen(partial_.c_str(), "wb");
  if (!file_) {
    UnregisterTemporary(partial_);
    throw std::runtime_error(path_.string() + ": cannot create " + partial_.string());
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
}

AtomicFileWriter::~AtomicFileWriter() { Abandon(); }

void AtomicFileWriter::Abandon() {
  if (!file_) return;
  std::fclose(file_);
  file_ = nullptr;
  DiscardPartial(partial_);
}

void AtomicFileWriter::Write(std::string_view text) {
  if (!file_) throw std::logic_error(path_.string() + ": Write() after Commit()");
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size())
    throw std::runtime_error(path_.string() + ": write error");
}

void AtomicFileWriter::Commit() {
  if (!file_) throw std::logic_error(path_.string() + ": Commit() called twice");
  const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) {
    DiscardPartial(partial_);
    throw std::runtime_error(path_.string() + ": write error");
  }
  CommitPartial(partial_, path_);
}

void CheckFolderFree(const fs::path& path, const std::string& refusal) {
  if (fs::exists(path) && (!fs::is_directory(path) || !fs::is_empty(path)))
    throw std::runtime_error(path.string() + " already exists and is not empty; " + refusal);
}

StagingFolder::StagingFolder(fs::path path, const std::string& refusal)
    : path_(path.has_filename() ? std::move(path) : path.parent_path()), refusal_(refusal) {
  CheckFolderFree(path_, refusal_);
  staging_ = path_;
  staging_ += ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(staging_, ec);
  RegisterTemporary(staging_);
  fs::create_directories(staging_, ec);
  if (ec) {
    UnregisterTemporary(staging_);
    throw std::runtime_error(path_.string() + ": cannot create " + staging_.string());
  }
}

StagingFolder::~StagingFolder() {
  if (committed_) return;
  Discard();
}

void StagingFolder::Discard() {
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
  UnregisterTemporary(staging_);
}

void StagingFolder::Commit() {
  std::error_code ec;
  try {
    CheckFolderFree(path_, refusal_);
  } catch (...) {
    Discard();
    throw;
  }
  if (fs::exists(path_)) fs::remove(path_, ec);  // empty, checked above
  fs::rename(staging_, path_, ec);
  if (ec) {
    Discard();
    throw std::runtime_error(path_.string() + ": cannot rename " + staging_.string() + ": " +
                             ec.message());
  }
  UnregisterTemporary(staging_);
  committed_ = true;
}

}  // namespace avp
