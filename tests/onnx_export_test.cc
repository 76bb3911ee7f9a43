// The ONNX export (nn/onnx_export.h): the model passes ONNX's checker, carries
// its interface in the metadata, and — run by ONNX Runtime, the runtime robot
// stacks use, not by anything of pse — acts as the Eigen policy does.
#include "nn/onnx_export.h"

#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "core/error.h"
#include "core/file_io.h"
#include "nn/eigen_policy.h"
#include "nn/model_spec.h"
#include "tests/util/random_snapshot.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

namespace fs = std::filesystem;

std::map<std::string, std::string> Metadata(const std::string& bytes) {
  onnx::ModelProto model;
  EXPECT_TRUE(model.ParseFromString(bytes));
  std::map<std::string, std::string> out;
  for (const auto& e : model.metadata_props()) out[e.key()] = e.value();
  return out;
}

std::vector<double> ReadDoubles(const std::string& path) {
  const std::string bytes = ReadWholeFile(path).value_or("");
  std::vector<double> out(bytes.size() / sizeof(double));
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(double));
  return out;
}

TEST(OnnxExportTest, ModelCarriesItsInterfaceInTheMetadata) {
  proto::WeightsSnapshot s = testing::RandomMlpSnapshot(nn::MlpSpec(10, 40, 2, false, {16}, true), 3);
  s.mutable_spec()->set_obs_slots("v2 s ps");
  s.set_version(42);
  const auto meta = Metadata(nn::OnnxModelBytes(s, {{"pse.task", "formation_change"}}));
  EXPECT_EQ(meta.at("pse.obs_dim"), "10");
  EXPECT_EQ(meta.at("pse.action_dim"), "2");
  EXPECT_EQ(meta.at("pse.discrete_actions"), "false");
  EXPECT_EQ(meta.at("pse.obs_slots"), "v2 s ps");
  EXPECT_EQ(meta.at("pse.version"), "42");
  EXPECT_EQ(meta.at("pse.task"), "formation_change");
  EXPECT_NE(meta.at("pse.spec").find("hidden_sizes: 16"), std::string::npos) << meta.at("pse.spec");
}

TEST(OnnxExportTest, GraphNetworksAndMalformedSnapshotsAreRefusedByName) {
  proto::WeightsSnapshot mpn = testing::RandomMlpSnapshot(nn::MlpSpec(10, 40, 2, false, {16}, false), 1);
  mpn.mutable_spec()->set_network(proto::MPN);
  try {
    nn::OnnxModelBytes(mpn);
    FAIL() << "exported an MPN";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("MPN"), std::string::npos) << e.what();
  }
  proto::WeightsSnapshot broken = testing::RandomMlpSnapshot(nn::MlpSpec(10, 40, 2, false, {16}, false), 1);
  for (auto& t : *broken.mutable_tensors()) {
    if (t.name() == "actor.fc0.bias") t.mutable_data()->RemoveLast();
  }
  try {
    nn::OnnxModelBytes(broken);
    FAIL() << "exported a malformed snapshot";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("actor.fc0.bias"), std::string::npos) << e.what();
  }
}

// ONNX Runtime comes from npm (onnxruntime-node): `make onnxruntime` installs it into the build tree.
TEST(OnnxExportTest, OnnxRuntimeActsAsTheEigenPolicyOnAThousandObservations) {
  const std::string modules = PSE_ONNXRUNTIME_NODE_MODULES;
  if (!fs::exists(modules + "/onnxruntime-node/package.json")) {
    GTEST_SKIP() << "SKIPPED: ONNX Runtime is not installed in " << modules
                 << ": `make onnxruntime` installs npm's onnxruntime-node@1.20.1 (needs Debian's nodejs and npm and "
                    "the npm registry); without it the exported model is checked by ONNX's checker only";
  }
  constexpr int kRows = 1000, kObs = 10;
  struct Case {
    bool discrete, norm;
    const char* activation;
    bool squash;
  };
  for (const Case c : {Case{false, true, "relu", false}, Case{true, true, "relu", false},
                       Case{false, false, "tanh", true}, Case{true, false, "tanh", false}}) {
    SCOPED_TRACE(std::string(c.discrete ? "discrete " : "continuous ") + c.activation + (c.norm ? " norm" : "") +
                 (c.squash ? " squash" : ""));
    proto::ModelSpec spec = nn::MlpSpec(kObs, 40, c.discrete ? 121 : 2, c.discrete, {64, 64}, c.norm, c.activation);
    spec.set_squash_means(c.squash);
    const proto::WeightsSnapshot snapshot = testing::RandomMlpSnapshot(spec, 7);
    const std::string dir = ::testing::TempDir() + "/onnx-" + std::to_string(::getpid());
    fs::create_directories(dir);
    const std::string model = dir + "/policy.onnx", obs_file = dir + "/obs.f32", out = dir + "/out";
    nn::ExportOnnx(snapshot, model);

    const Eigen::MatrixXf obs = Eigen::MatrixXf::Random(kRows, kObs) * 3;
    const Eigen::Matrix<float, kRows, kObs, Eigen::RowMajor> row_major = obs;
    WriteFileAtomically(obs_file, std::string_view(reinterpret_cast<const char*>(row_major.data()),
                                                   sizeof(float) * kRows * kObs));
    const testing::CommandOutcome run = testing::RunCommand(
        {"/usr/bin/env", "NODE_PATH=" + modules, "node", testing::SourcePath("tests/onnx/run_onnx.js"), model, obs_file,
         std::to_string(kRows), std::to_string(kObs), out});
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const std::string head = c.discrete ? "logits" : "mean";
    EXPECT_NE(run.output.find("\"" + head + "\""), std::string::npos) << run.output;

    const nn::EigenPolicy eigen = nn::EigenPolicy::FromSnapshot(snapshot);
    const Eigen::MatrixXf expected = eigen.Forward(obs);
    const std::vector<double> got = ReadDoubles(out + "-" + head + ".f64");
    ASSERT_EQ(got.size(), static_cast<size_t>(expected.size()));
    // To 1e-5 of each value's size (at least 1): 121 logits of random weights reach ±20, where float32
    // sums in another order differ by a few 1e-6 per unit.
    double worst = 0;
    for (int r = 0; r < kRows; ++r)
      for (int k = 0; k < expected.cols(); ++k)
        worst = std::max(worst, std::abs(got[static_cast<size_t>(r * expected.cols() + k)] - expected(r, k)) /
                                    std::max(1.0, std::abs(double(expected(r, k)))));
    EXPECT_LE(worst, 1e-5) << head;

    std::mt19937_64 rng(1);
    const Eigen::MatrixXf mode = eigen.Act(obs, rng, /*deterministic=*/true).actions;
    const std::vector<double> action = ReadDoubles(out + "-action.f64");
    ASSERT_EQ(action.size(), static_cast<size_t>(mode.size()));
    int mismatched = 0;
    for (int r = 0; r < kRows; ++r)
      for (int k = 0; k < mode.cols(); ++k)
        mismatched += std::abs(action[static_cast<size_t>(r * mode.cols() + k)] - mode(r, k)) > 1e-5 ? 1 : 0;
    EXPECT_EQ(mismatched, 0) << "of " << mode.size() << " action values";
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace pse
