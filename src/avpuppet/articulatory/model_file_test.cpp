#include "avpuppet/articulatory/model_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "avpuppet/articulatory/testing/synthetic_face.h"
#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::articulatory {
namespace {

using avp::testing::ErrorOf;
using avp::testing::TempDir;

ArticulatoryModel Trained() {
  std::vector<Shape68> shapes;
  for (const auto& f : testing::SyntheticSequence({.frames = 300})) shapes.push_back(f.observed);
  return TrainModel(shapes, {.speaker = "synthetic", .inputs = {"a.csv", "b.mp4"}});
}

TEST(ModelFile, RoundTripIsExact) {
  const ArticulatoryModel model = Trained();
  TempDir dir;
  SaveModel(dir / "m.json", model);
  const ArticulatoryModel back = LoadModel(dir / "m.json");
  EXPECT_EQ(back.mean, model.mean);
  EXPECT_EQ(back.loadings, model.loadings);
  EXPECT_EQ(back.rotation_loadings, model.rotation_loadings);
  EXPECT_EQ(back.variance.rotation_share, model.variance.rotation_share);
  EXPECT_EQ(back.variance.share, model.variance.share);
  EXPECT_EQ(back.variance.residual_share, model.variance.residual_share);
  EXPECT_EQ(back.variance.residual_components, model.variance.residual_components);
  EXPECT_EQ(back.variance.total_variance, model.variance.total_variance);
  EXPECT_EQ(back.provenance.speaker, "synthetic");
  EXPECT_EQ(back.provenance.inputs, model.provenance.inputs);
  EXPECT_EQ(back.provenance.frames, model.provenance.frames);
  EXPECT_EQ(back.provenance.created, model.provenance.created);
  // And so the same fit, bit for bit.
  const Shape68 face = testing::Articulate({.jaw_drop = 5.0, .rounding = 1.0});
  const ArticulatoryFit a = FitShape(model, face), b = FitShape(back, face);
  EXPECT_EQ(a.parameters, b.parameters);
  EXPECT_EQ(ModelToJson(back), ModelToJson(model));
}

TEST(ModelFile, ReportNamesEveryParameter) {
  const std::string report = FormatVarianceReport(Trained());
  for (std::string_view name : kParameterNames) EXPECT_NE(report.find(name), std::string::npos);
  EXPECT_NE(report.find("residual"), std::string::npos);
}

TEST(ModelFile, BadFilesGiveClearErrors) {
  const std::string good = ModelToJson(Trained());
  const auto error_for = [](const std::string& text) {
    return ErrorOf([&] { ModelFromJson(text, "m.json"); });
  };
  EXPECT_NE(error_for("{not json").find("not valid JSON"), std::string::npos);
  // A number JSON cannot hold is the file's fault too, named as such.
  EXPECT_NE(error_for("{\"n_points\": 1e400}").find("m.json: not valid JSON"), std::string::npos)
      << error_for("{\"n_points\": 1e400}");
  // Found by the model_json fuzzer: the JSON parser's message echoes the bytes it stopped at
  // (a DEL here), which the one-line error must not carry raw.
  const std::string echoed = error_for("{\"mean\": [85.85]\x7f}");
  EXPECT_EQ(echoed.find('\x7f'), std::string::npos) << echoed;
  EXPECT_NE(echoed.find("\\x7f"), std::string::npos) << echoed;
  EXPECT_NE(error_for("{}").find("not an articulatory model"), std::string::npos);
  std::string other_version = good;
  other_version.replace(other_version.find("\"version\": 1"), 12, "\"version\": 9");
  EXPECT_NE(error_for(other_version).find("version 9"), std::string::npos);
  std::string truncated_mean = good;
  truncated_mean.replace(truncated_mean.find("\"mean\": ["), 9, "\"mean\": [[1, 2], ");
  EXPECT_NE(error_for(truncated_mean).find("mean"), std::string::npos);
  std::string renamed = good;
  renamed.replace(renamed.find("\"lips2\""), 7, "\"lipsX\"");
  EXPECT_NE(error_for(renamed).find("must be lips2"), std::string::npos);
  EXPECT_EQ(error_for(good), "");
  TempDir dir;
  EXPECT_NE(ErrorOf([&] { LoadModel(dir / "missing.json"); }).find("missing.json"),
            std::string::npos);
}

}  // namespace
}  // namespace avp::articulatory
