#include "avpuppet/core/testing/fuzz_input.h"

#include <unistd.h>

#include <fstream>
#include <system_error>

#include "avpuppet/core/message_text.h"

namespace avp::testing {

namespace fs = std::filesystem;

namespace {

struct Scratch {
  fs::path path;
  Scratch() {
    std::error_code ec;
    const fs::path base =
        fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    path = base / ("avpuppet_fuzz_" + std::to_string(::getpid()));
    fs::remove_all(path, ec);
    fs::create_directories(path);
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

}  // namespace

const fs::path& FuzzScratchDir() {
  static const Scratch scratch;
  return scratch.path;
}

fs::path WriteFuzzInput(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const fs::path path = FuzzScratchDir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) FuzzFinding("could not write the fuzz input", path.string());
  return path;
}

void FuzzFinding(std::string_view what, std::string_view detail) {
  std::fprintf(stderr, "fuzz finding: %.*s\n", static_cast<int>(what.size()), what.data());
  if (!detail.empty()) std::fprintf(stderr, "  message: %s\n", OneLine(detail, 400).c_str());
  std::abort();
}

bool IsOneLineNaming(std::string_view message, const fs::path& file) {
  for (const char c : message) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) return false;
  }
  return message.find(file.filename().string()) != std::string_view::npos;
}

}  // namespace avp::testing
