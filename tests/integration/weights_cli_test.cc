// A robot's path to a policy: `pse pull-weights` from a separate process joins
// a running cluster's weights topic, then `pse eval` runs the file offline.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/file_io.h"
#include "core/process.h"
#include "core/sha256.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

using std::chrono::milliseconds;

std::string ReadFile(const std::string& path) { return ReadWholeFile(path).value_or(""); }

using testing::JsonNumber;

TEST(WeightsCliTest, PullsTheNewestWeightsFromARunningClusterAndEvaluatesThem) {
  const std::string run = "weights-" + std::to_string(::getpid());
  const std::string out = ::testing::TempDir() + "/" + run;
  std::filesystem::remove_all(out);
  const std::string config = testing::SourcePath("configs/tiny.pbtxt");
  ChildProcess up({testing::BinaryPath("pse"), "up", "--config", config, "--actors", "1", "--duration", "90", "--steps", "0", "--out",
                   out, "--run", run},
                  SpawnOptions::CapturingStdout());
  ASSERT_TRUE(up.WaitForLine("started actor-0", milliseconds(20000)));

  const std::string file = out + "/policy.pb", module = out + "/policy.pt";
  const testing::CommandOutcome pulled = testing::RunPse(
      {"pull-weights", "--run", run, "--config", config, "--wait", "30", "--out", file, "--export", module, "--json"},
      milliseconds(60000));
  up.Signal(SIGTERM);
  ASSERT_EQ(pulled.exit_code, 0) << pulled.output;
  EXPECT_GE(JsonNumber(pulled.output, "version"), 1) << pulled.output;
  EXPECT_NE(pulled.output.find("\"algorithm\": \"MAPPO\""), std::string::npos) << pulled.output;
  EXPECT_NE(pulled.output.find("\"sha256\": \"" + Sha256Hex(ReadFile(file)) + "\""), std::string::npos)
      << "checksum of the file: " << pulled.output;
  EXPECT_EQ(ReadFile(module).substr(0, 2), "PK") << "a TorchScript archive (zip)";
  EXPECT_EQ(up.Wait(milliseconds(30000)).value_or(-1), 0) << "pse up stops cleanly on SIGTERM";

  // Offline: no cluster, no DDS peer.
  const testing::CommandOutcome json =
      testing::RunPse({"eval", "--weights", file, "--task", "navigation", "--level", "1", "--episodes", "4", "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.output;
  EXPECT_EQ(JsonNumber(json.output, "episodes"), 4);
  EXPECT_EQ(JsonNumber(json.output, "steps"), 100) << "4 whole episodes of tiny's 25 steps";
  EXPECT_TRUE(std::isfinite(JsonNumber(json.output, "mean_return"))) << json.output;
  const double success = JsonNumber(json.output, "success_rate");
  EXPECT_GE(success, 0);
  EXPECT_LE(success, 1);
  EXPECT_NE(json.output.find("\"risky_state_rate\": null"), std::string::npos) << "navigation defines no risky gap";
  const testing::CommandOutcome again =
      testing::RunPse({"eval", "--weights", file, "--task", "navigation", "--level", "1", "--episodes", "4", "--json"});
  EXPECT_EQ(JsonNumber(again.output, "mean_return"), JsonNumber(json.output, "mean_return")) << "reproducible";

  const testing::CommandOutcome text = testing::RunPse({"eval", "--weights", file, "--task", "navigation", "--episodes", "2"});
  ASSERT_EQ(text.exit_code, 0) << text.output;
  for (const char* metric : {"mean return", "success rate", "risky-state rate"}) {
    EXPECT_NE(text.output.find(metric), std::string::npos) << text.output;
  }
  const testing::CommandOutcome wrong = testing::RunPse({"eval", "--weights", file, "--task", "formation_change"});
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.output.find("observations of size"), std::string::npos) << wrong.output;
}

TEST(WeightsCliTest, NoLearnerMeansAClearErrorAfterTheWait) {
  const testing::CommandOutcome r = testing::RunPse(
      {"pull-weights", "--run", "nobody-" + std::to_string(::getpid()), "--wait", "1", "--out", ::testing::TempDir() + "/x.pb"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("no weights"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(::testing::TempDir() + "/x.pb"));
}

TEST(WeightsCliTest, MissingOrForeignWeightsFileIsAClearError) {
  const testing::CommandOutcome missing = testing::RunPse({"eval", "--weights", "/nonexistent/w.pb", "--task", "navigation"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("cannot read weights file '/nonexistent/w.pb'"), std::string::npos) << missing.output;
  const std::string junk = ::testing::TempDir() + "/junk.pb";
  std::ofstream(junk) << "this is not a snapshot";
  const testing::CommandOutcome foreign = testing::RunPse({"eval", "--weights", junk, "--task", "navigation"});
  EXPECT_EQ(foreign.exit_code, 1);
  EXPECT_NE(foreign.output.find("is neither a weights snapshot"), std::string::npos) << foreign.output;
}

}  // namespace
}  // namespace pse
