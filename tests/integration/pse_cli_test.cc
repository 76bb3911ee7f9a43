// The `pse` command as a user runs it: exit codes and what it prints.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include "core/process.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

using std::chrono::milliseconds;

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr together.
};

Outcome RunPse(const std::vector<std::string>& args, milliseconds timeout = milliseconds(60000)) {
  // Through sh so that stderr joins stdout in the captured pipe.
  std::string command = "exec '" + testing::BinaryPath("pse") + "'";
  for (const auto& a : args) command += " '" + a + "'";
  command += " 2>&1";
  ChildProcess child({"/bin/sh", "-c", command}, SpawnOptions{/*capture_stdout=*/true, {}});
  Outcome outcome;
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  // Until EOF (the child closed stdout) or the deadline.
  while (std::chrono::steady_clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - std::chrono::steady_clock::now());
    if (!child.ReadLine(&line, left)) break;
    outcome.output += line + "\n";
  }
  outcome.exit_code = child.Wait(milliseconds(5000)).value_or(-1);
  return outcome;
}

std::string TempCopyWithLine(const std::string& source, int line_number, const std::string& new_line) {
  std::ifstream in(source);
  std::ostringstream out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) out << (n == line_number ? new_line : line) << "\n";
  const std::string path = ::testing::TempDir() + "/formation_change.pbtxt";
  std::ofstream(path) << out.str();
  return path;
}

TEST(PseCliTest, HelpListsCommandsAndEverySubcommandHasHelp) {
  const Outcome top = RunPse({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.output.find("config check"), std::string::npos) << top.output;
  for (const auto& sub : std::vector<std::vector<std::string>>{{"config", "check"}, {"bench", "bus"}}) {
    const Outcome help = RunPse({sub[0], sub[1], "--help"});
    EXPECT_EQ(help.exit_code, 0) << sub[0] << " " << sub[1];
    EXPECT_NE(help.output.find("usage: pse " + sub[0] + " " + sub[1]), std::string::npos) << help.output;
  }
  EXPECT_NE(RunPse({"frobnicate"}).exit_code, 0);
}

TEST(PseCliTest, ConfigCheckAcceptsTheShippedConfig) {
  const Outcome ok = RunPse({"config", "check", testing::SourcePath("configs/formation_change.pbtxt")});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("task: FORMATION_CHANGE"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("gae_lambda: 0.95"), std::string::npos) << "defaults are printed too";
}

TEST(PseCliTest, ConfigCheckNamesFileLineAndMisspelledField) {
  const std::string path =
      TempCopyWithLine(testing::SourcePath("configs/formation_change.pbtxt"), 7, "levle: 2.0");
  const Outcome bad = RunPse({"config", "check", path});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("formation_change.pbtxt:7"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("levle"), std::string::npos) << bad.output;
}

TEST(PseCliTest, ConfigCheckNamesAnOutOfRangeValue) {
  const std::string path =
      TempCopyWithLine(testing::SourcePath("configs/formation_change.pbtxt"), 7, "level: -2.0");
  const Outcome bad = RunPse({"config", "check", path});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("formation_change.pbtxt:7: field 'level' must be >= 0"), std::string::npos)
      << bad.output;
}

TEST(PseCliTest, BusBenchPrintsJsonWithRatio) {
  const std::string domain = std::to_string(100 + ::getpid() % 120);
  const Outcome bench = RunPse({"bench", "bus", "--json", "--messages", "200", "--rounds", "1", "--domain", domain},
                               milliseconds(120000));
  ASSERT_EQ(bench.exit_code, 0) << bench.output;
  const size_t last = bench.output.rfind('{');
  ASSERT_NE(last, std::string::npos) << bench.output;
  const std::string json = bench.output.substr(last);
  for (const char* key : {"\"msgs_per_s\"", "\"mb_per_s\"", "\"ratio\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << json;
  }
  const double ratio = std::stod(json.substr(json.find("\"ratio\": ") + 9));
  EXPECT_GT(ratio, 0.0) << json;
}

}  // namespace
}  // namespace pse
