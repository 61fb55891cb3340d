#include "avpuppet/cli/output_guard.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "avpuppet/core/testing/temp_dir.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;

// A command shaped like `params`: a positional input, --model, --face, -o and --params-out.
std::string Guard(std::vector<std::string> args) {
  CLI::App app{"test"};
  CLI::App* c = app.add_subcommand("params", "");
  std::string input, model, face, output, params_out;
  c->add_option("input", input)->required();
  c->add_option("--model", model);
  c->add_option("--face", face);
  c->add_option("-o,--output", output)->required();
  c->add_option("--params-out", params_out);
  args.insert(args.begin(), "params");
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first
  app.parse(args);
  return OutputOverInput(*c);
}

void Touch(const fs::path& p) { std::ofstream(p) << "x\n"; }

TEST(OutputGuard, RefusesAnOutputThatIsAnInputThroughAnyPath) {
  testing::TempDir dir;
  const fs::path in = dir / "in.csv";
  Touch(in);
  EXPECT_EQ(Guard({in.string(), "-o", (dir / "out.csv").string()}), "");
  const std::string same = Guard({in.string(), "-o", in.string()});
  EXPECT_NE(same.find("--output " + in.string() + " is the input"), std::string::npos) << same;
  EXPECT_NE(same.find("(input)"), std::string::npos) << same;
  // Another spelling, a symbolic link, a hard link: the same file.
  EXPECT_NE(Guard({in.string(), "-o", (dir / "." / "in.csv").string()}), "");
  fs::create_symlink(in, dir / "link.csv");
  EXPECT_NE(Guard({in.string(), "-o", (dir / "link.csv").string()}), "");
  fs::create_hard_link(in, dir / "hard.csv");
  EXPECT_NE(Guard({(dir / "hard.csv").string(), "-o", in.string()}), "");
  // Over an option's input, and from --params-out.
  Touch(dir / "m.json");
  const std::string model =
      Guard({in.string(), "--model", (dir / "m.json").string(), "-o", (dir / "m.json").string()});
  EXPECT_NE(model.find("(--model)"), std::string::npos) << model;
  EXPECT_NE(Guard({in.string(), "-o", (dir / "o.csv").string(), "--params-out", in.string()}), "");
}

TEST(OutputGuard, RefusesTwoOutputsNamingOneFile) {
  testing::TempDir dir;
  const fs::path in = dir / "in.csv";
  Touch(in);
  const fs::path out = dir / "out.csv";
  const std::string both = Guard(
      {in.string(), "-o", out.string(), "--params-out", (dir / "sub" / ".." / "out.csv").string()});
  EXPECT_NE(both.find("--output and --params-out both name"), std::string::npos) << both;
  EXPECT_FALSE(fs::exists(out));
}

TEST(OutputGuard, ATablesSidecarIsAnOutputToo) {
  testing::TempDir dir;
  const fs::path in = dir / "in.csv";
  Touch(in);
  Touch(dir / "out.csv.json");
  const std::string over = Guard(
      {in.string(), "--model", (dir / "out.csv.json").string(), "-o", (dir / "out.csv").string()});
  EXPECT_NE(over.find("--output's sidecar " + (dir / "out.csv.json").string() + " is the input"),
            std::string::npos)
      << over;
  const std::string both = Guard({in.string(), "-o", (dir / "out.csv").string(), "--params-out",
                                  (dir / "out.csv.json").string()});
  EXPECT_NE(both.find("both name"), std::string::npos) << both;
  // A video output has no sidecar.
  EXPECT_EQ(Guard({in.string(), "--model", (dir / "out.csv.json").string(), "-o",
                   (dir / "out.mp4").string()}),
            "");
}

TEST(OutputGuard, LeavesValuesThatAreNotFilesAlone) {
  testing::TempDir dir;
  const fs::path in = dir / "in.csv";
  Touch(in);
  // An option value that happens to be the output's name but no file: nothing to destroy.
  EXPECT_EQ(Guard({in.string(), "--face", "largest", "-o", "largest"}), "");
  // An existing output that is no input is the command's to replace.
  Touch(dir / "old.csv");
  EXPECT_EQ(Guard({in.string(), "-o", (dir / "old.csv").string()}), "");
}

}  // namespace
}  // namespace avp::cli
