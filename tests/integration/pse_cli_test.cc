// The `pse` command as a user runs it: exit codes and what it prints.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/file_io.h"
#include "core/process.h"
#include "tests/util/test_util.h"
#include "tools/status_csv.h"

namespace pse {
namespace {

using std::chrono::milliseconds;

using testing::RunPse;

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
  const testing::CommandOutcome top = RunPse({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.output.find("config check"), std::string::npos) << top.output;
  // Every command the help lists, the light ones and those pse hands to
  // pse-torch alike (a command missing from pse-torch's table fails here).
  std::vector<std::string> listed;
  {
    std::istringstream lines(top.output.substr(top.output.find("commands:")));
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line)) {
      if (line.size() > 20 && line.rfind("  ", 0) == 0) listed.push_back(line.substr(2, line.find_last_not_of(' ', 19) - 1));
    }
  }
  EXPECT_GE(listed.size(), 23u) << top.output;
  for (const char* must : {"config check", "train", "up", "bench pipeline", "security init", "eval"}) {
    EXPECT_NE(std::find(listed.begin(), listed.end(), must), listed.end()) << must << " is not listed: " << top.output;
  }
  for (const std::string& sub : listed) {
    std::vector<std::string> args;
    std::istringstream words(sub);
    for (std::string w; words >> w;) args.push_back(w);
    args.push_back("--help");
    const testing::CommandOutcome help = RunPse(args);
    EXPECT_EQ(help.exit_code, 0) << sub;
    EXPECT_NE(help.output.find("usage: pse " + sub), std::string::npos) << help.output;
  }
  EXPECT_NE(RunPse({"frobnicate"}).exit_code, 0);
}

// The processes that train (the learner service; pse-torch: pse train and the
// benches) allocate with tcmalloc: under glibc's malloc their two update
// threads contended on its arena locks (cmake/pse_helpers.cmake).
TEST(PseCliTest, TheTrainingProcessesLinkTcmalloc) {
  for (const char* binary : {"pse-learner", "pse-torch"}) {
    const testing::CommandOutcome needed = testing::RunCommand({"readelf", "-d", testing::BinaryPath(binary)});
    ASSERT_EQ(needed.exit_code, 0) << needed.output;
    EXPECT_NE(needed.output.find("[libtcmalloc_minimal.so.4]"), std::string::npos) << binary << ":\n" << needed.output;
  }
}

// `pse` links no LibTorch, so the service's commands start without its half
// second; the LibTorch commands run in pse-torch beside it, and without it
// they say so instead of failing obscurely.
TEST(PseCliTest, PseLinksNoLibTorchAndHandsTheTorchCommandsToPseTorch) {
  const testing::CommandOutcome needed = testing::RunCommand({"readelf", "-d", testing::BinaryPath("pse")});
  ASSERT_EQ(needed.exit_code, 0) << needed.output;
  EXPECT_NE(needed.output.find("(NEEDED)"), std::string::npos) << needed.output;
  for (const char* lib : {"libtorch", "libc10"}) EXPECT_EQ(needed.output.find(lib), std::string::npos) << needed.output;
  const testing::CommandOutcome torch_half = testing::RunCommand({"readelf", "-d", testing::BinaryPath("pse-torch")});
  EXPECT_NE(torch_half.output.find("libtorch"), std::string::npos) << "the LibTorch half links no LibTorch?";

  const std::string alone = ::testing::TempDir() + "/pse-alone-" + std::to_string(::getpid());
  std::filesystem::create_directories(alone);
  std::filesystem::copy_file(testing::BinaryPath("pse"), alone + "/pse", std::filesystem::copy_options::overwrite_existing);
  const testing::CommandOutcome train = testing::RunCommand({alone + "/pse", "train", "--help"});
  EXPECT_EQ(train.exit_code, 1);
  EXPECT_NE(train.output.find("pse train: cannot start "), std::string::npos) << train.output;
  EXPECT_NE(train.output.find(std::to_string(::getpid()) + "/pse-torch (No such file or directory)"), std::string::npos)
      << train.output;
  const testing::CommandOutcome up = testing::RunCommand({alone + "/pse", "up", "--help"});
  EXPECT_EQ(up.exit_code, 0) << up.output;  // The light half needs nothing beside it.
  std::filesystem::remove_all(alone);
}

TEST(PseCliTest, ConfigCheckAcceptsTheShippedConfig) {
  const testing::CommandOutcome ok = RunPse({"config", "check", testing::SourcePath("configs/formation_change.pbtxt")});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("task: FORMATION_CHANGE"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("gae_lambda: 0.95"), std::string::npos) << "defaults are printed too";
}

TEST(PseCliTest, ConfigCheckNamesFileLineAndMisspelledField) {
  const std::string path =
      TempCopyWithLine(testing::SourcePath("configs/formation_change.pbtxt"), 7, "levle: 2.0");
  const testing::CommandOutcome bad = RunPse({"config", "check", path});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("formation_change.pbtxt:7"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("levle"), std::string::npos) << bad.output;
}

TEST(PseCliTest, ConfigCheckNamesAnOutOfRangeValue) {
  const std::string path =
      TempCopyWithLine(testing::SourcePath("configs/formation_change.pbtxt"), 7, "level: -2.0");
  const testing::CommandOutcome bad = RunPse({"config", "check", path});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("formation_change.pbtxt:7: field 'level' must be >= 0"), std::string::npos)
      << bad.output;
}

TEST(PseCliTest, BusBenchPrintsJsonWithRatio) {
  const std::string domain = std::to_string(100 + ::getpid() % 120);
  const testing::CommandOutcome bench = RunPse({"bench", "bus", "--json", "--messages", "200", "--rounds", "1", "--domain", domain},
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

TEST(PseCliTest, SecureBusBenchComparesEncryptedWithPlain) {
  const std::string domain = std::to_string(100 + ::getpid() % 120);
  const testing::CommandOutcome bench = RunPse(
      {"bench", "bus", "--secure", "--json", "--messages", "200", "--rounds", "1", "--domain", domain},
      milliseconds(180000));
  ASSERT_EQ(bench.exit_code, 0) << bench.output;
  EXPECT_NE(bench.output.find("bus bench (DDS Security)"), std::string::npos) << bench.output;
  const std::string json = testing::LastLine(bench.output);
  EXPECT_NE(json.find("\"bench\": \"bus_secure\""), std::string::npos) << json;
  EXPECT_GT(testing::JsonNumber(json, "secure_msgs_per_s"), 0) << json;
  EXPECT_GT(testing::JsonNumber(json, "ratio"), 0) << json;
}

using testing::JsonNumber;
using testing::LastLine;

TEST(PseCliTest, QuantifyFormationChangeAtLevelZeroIsSymmetric) {
  const testing::CommandOutcome q = RunPse({"quantify", "--task", "formation_change", "--level", "0", "--json"});
  ASSERT_EQ(q.exit_code, 0) << q.output;
  const std::string json = LastLine(q.output);
  EXPECT_GE(JsonNumber(json, "D_mean"), 0.999) << json;
  EXPECT_EQ(JsonNumber(json, "samples"), 200) << json;
  for (const char* key : {"\"task\": \"formation_change\"", "\"level\"", "\"D_std\"", "\"D_per_rotation\": ["}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
}

// Wildlife's slip along +x breaks the rotations more as the level grows; at
// level 0 the twin's poacher, carried through g, keeps D at exactly 1.
TEST(PseCliTest, QuantifyWildlifeFallsWithTheLevel) {
  double previous = 2;
  for (const char* level : {"0", "4", "8"}) {
    const testing::CommandOutcome q =
        RunPse({"quantify", "--task", "wildlife", "--grid-size", "5", "--level", level, "--samples", "300", "--json"});
    ASSERT_EQ(q.exit_code, 0) << q.output;
    const double d = JsonNumber(LastLine(q.output), "D_mean");
    if (std::string(level) == "0") {
      EXPECT_EQ(d, 1.0) << q.output;
    }
    EXPECT_LT(d, previous - (std::string(level) == "0" ? 0.0 : 0.03)) << "level " << level << ": " << q.output;
    previous = d;
  }
}

// The three methods of the paper's Fig. 6 train, act and evaluate through
// the CLI on a few iterations; the services refuse the graph networks.
TEST(PseCliTest, WildlifeNetworksTrainAndEvaluate) {
  for (const char* variant : {"mpn", "eq-mpn", "mpn-pse"}) {
    const std::string out = ::testing::TempDir() + "/wildlife-" + variant;
    const testing::CommandOutcome t = RunPse({"train", "--config", testing::SourcePath("configs/wildlife.pbtxt"),
                                             "--variant", variant, "--steps", "800", "--out", out, "--quiet"},
                                            milliseconds(120000));
    ASSERT_EQ(t.exit_code, 0) << t.output;
    EXPECT_NE(t.output.find("10 iterations"), std::string::npos) << t.output;
    const testing::CommandOutcome e = RunPse({"eval", "--weights", out + "/checkpoints/ckpt-00000010.pb", "--config",
                                             testing::SourcePath("configs/wildlife.pbtxt"), "--episodes", "20", "--json"});
    ASSERT_EQ(e.exit_code, 0) << e.output;
    EXPECT_GT(JsonNumber(LastLine(e.output), "episodes"), 0) << e.output;
  }
  const std::string png = ::testing::TempDir() + "/wildlife.png";
  const testing::CommandOutcome r = RunPse({"render", "--task", "wildlife", "--grid-size", "5", "--size", "120", "--out", png});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const testing::CommandOutcome up = RunPse({"up", "--config", testing::SourcePath("configs/wildlife.pbtxt")});
  EXPECT_NE(up.exit_code, 0);
  EXPECT_NE(up.output.find("pse train"), std::string::npos) << up.output;
}

// --copy-novelty on a policy's own batch: navigation's random landmarks make
// every copy a state the batch has not seen, as far from it as fresh rows.
TEST(PseCliTest, QuantifyCopyNoveltyMeasuresAPolicysBatch) {
  const std::string out = ::testing::TempDir() + "/cli-novelty";
  std::filesystem::remove_all(out);
  const std::string config = testing::SourcePath("configs/tiny.pbtxt");
  const testing::CommandOutcome train = RunPse({"train", "--config", config, "--steps", "100", "--out", out});
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const std::string ckpt = out + "/checkpoints/ckpt-00000002.pb";
  const testing::CommandOutcome q =
      RunPse({"quantify", "--config", config, "--policy", ckpt, "--copy-novelty", "--group", "d4", "--json"});
  ASSERT_EQ(q.exit_code, 0) << q.output;
  EXPECT_NE(q.output.find("flip_rot270"), std::string::npos) << q.output;  // Every D4 element.
  const std::string json = LastLine(q.output);
  EXPECT_GT(testing::JsonNumber(json, "ratio"), 0.5) << json;
  EXPECT_LT(testing::JsonNumber(json, "ratio"), 2.0) << json;
  EXPECT_GT(testing::JsonNumber(json, "fresh_distance"), 0.1 * testing::JsonNumber(json, "spread")) << json;
  const testing::CommandOutcome no_policy = RunPse({"quantify", "--config", config, "--copy-novelty"});
  EXPECT_NE(no_policy.exit_code, 0);
  EXPECT_NE(no_policy.output.find("--copy-novelty needs --policy"), std::string::npos) << no_policy.output;
}

TEST(PseCliTest, QuantifyRejectsAnUnknownTask) {
  const testing::CommandOutcome q = RunPse({"quantify", "--task", "soccer"});
  EXPECT_NE(q.exit_code, 0);
  EXPECT_NE(q.output.find("unknown task 'soccer'"), std::string::npos) << q.output;
}

TEST(PseCliTest, BenchSimPrintsEveryTaskAndTheWorstRatio) {
  const testing::CommandOutcome b = RunPse({"bench", "sim", "--json", "--steps", "100", "--rounds", "1"}, milliseconds(120000));
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const std::string json = LastLine(b.output);
  for (const char* task : {"formation_change", "navigation", "predator_prey", "wildlife_5x5", "wildlife_7x7"}) {
    EXPECT_NE(json.find(task), std::string::npos) << json;
  }
  EXPECT_NE(b.output.find("grid updates alone"), std::string::npos) << b.output;
  const double worst = JsonNumber(json, "worst_ratio");
  EXPECT_GT(worst, 0.0);
  EXPECT_LE(worst, 1.0);
  EXPECT_NE(b.output.find("32 robots"), std::string::npos) << b.output;
}

TEST(PseCliTest, RenderWritesAPng) {
  const std::string out = ::testing::TempDir() + "/fc.png";
  std::remove(out.c_str());
  const testing::CommandOutcome r = RunPse({"render", "--task", "formation_change", "--level", "2", "--size", "200", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream png(out, std::ios::binary);
  std::string head(8, '\0');
  png.read(&head[0], 8);
  EXPECT_EQ(head, std::string("\x89PNG\r\n\x1a\n", 8));
  png.seekg(0, std::ios::end);
  EXPECT_GT(static_cast<long>(png.tellg()), 200 * 200 * 3);  // Uncompressed RGB rows.
}

// train.csv leaves eval_* empty between evaluations: the reader pse bench
// pipeline uses keeps the other cells and leaves those out.
TEST(PseCliTest, StatusCsvReaderSkipsEmptyCells) {
  const std::string csv = ::testing::TempDir() + "/empty_cells.csv";
  std::ofstream(csv) << "iteration,eval_success,wall_s\n1,,0.5\n2,0.25,1.5\n";
  const auto rows = tools::ReadStatusCsv(csv);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].count("eval_success"), 0u);
  EXPECT_DOUBLE_EQ(rows[0].at("wall_s"), 0.5);
  EXPECT_DOUBLE_EQ(rows[1].at("eval_success"), 0.25);
}

// A trained formation-change policy: its mode measured at the run's end
// (train.csv's eval_* columns), evaluated on an unseen terrain, and drawn
// with a strip of frames.
TEST(PseCliTest, FormationChangePolicyIsEvaluatedOnUnseenTerrainAndRendered) {
  const std::string out = ::testing::TempDir() + "/cli-fc";
  std::filesystem::remove_all(out);
  const std::string config = testing::SourcePath("configs/formation_change.pbtxt");
  // Without the shipped warm start (40k demonstrated steps; train_test covers warm starts): 2 iterations.
  const testing::CommandOutcome train =
      RunPse({"train", "--config", config, "--steps", "800", "--warm-start", "0", "--out", out});
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_NE(train.output.find("mode: success"), std::string::npos) << train.output;
  std::ifstream csv(out + "/train.csv");
  std::string header, row, last;
  std::getline(csv, header);
  while (std::getline(csv, row)) last = row;
  EXPECT_NE(header.find("eval_return,eval_success,eval_risky"), std::string::npos) << header;
  EXPECT_EQ(last.find(",,,"), std::string::npos) << "the last iteration is evaluated: " << last;
  const std::string weights = out + "/checkpoints/ckpt-00000002.pb";

  const testing::CommandOutcome seen = RunPse({"eval", "--weights", weights, "--config", config, "--episodes", "2", "--json"});
  const testing::CommandOutcome unseen =
      RunPse({"eval", "--weights", weights, "--config", config, "--episodes", "2", "--terrain-seed", "2", "--json"});
  ASSERT_EQ(seen.exit_code, 0) << seen.output;
  ASSERT_EQ(unseen.exit_code, 0) << unseen.output;
  EXPECT_EQ(JsonNumber(LastLine(seen.output), "terrain_seed"), 1.0) << seen.output;
  EXPECT_EQ(JsonNumber(LastLine(unseen.output), "terrain_seed"), 2.0) << unseen.output;
  EXPECT_NE(JsonNumber(LastLine(seen.output), "mean_return"), JsonNumber(LastLine(unseen.output), "mean_return"));

  const std::string png = out + "/policy.png";
  const testing::CommandOutcome render =
      RunPse({"render", "--weights", weights, "--config", config, "--frames", "4", "--size", "160", "--out", png});
  ASSERT_EQ(render.exit_code, 0) << render.output;
  EXPECT_NE(render.output.find("weights policy"), std::string::npos) << render.output;
  EXPECT_NE(render.output.find("risky steps"), std::string::npos) << render.output;
  ASSERT_TRUE(std::filesystem::exists(out + "/policy-frames.png")) << render.output;
  // Four 80-pixel panels side by side, 4 pixels apart: width 332 in the PNG header.
  std::ifstream frames(out + "/policy-frames.png", std::ios::binary);
  std::string head(24, '\0');
  frames.read(&head[0], 24);
  const auto byte = [&](int i) { return static_cast<unsigned>(static_cast<unsigned char>(head[static_cast<size_t>(i)])); };
  EXPECT_EQ((byte(16) << 24) | (byte(17) << 16) | (byte(18) << 8) | byte(19), 4u * 80 + 3 * 4);
  const testing::CommandOutcome wrong = RunPse({"render", "--weights", weights, "--task", "navigation", "--out", png});
  EXPECT_NE(wrong.exit_code, 0);
  // Same size, other meaning: arena-frame observations for body-frame weights are refused.
  const std::string arena = out + "/arena_frame.pbtxt";
  std::ofstream(arena) << "task: FORMATION_CHANGE\nlevel: 2\nenv { formation_change { body_frame: false observe_centre: true } }\n";
  const testing::CommandOutcome frame = RunPse({"eval", "--weights", weights, "--config", arena, "--episodes", "1"});
  EXPECT_NE(frame.exit_code, 0);
  EXPECT_NE(frame.output.find("laid out as"), std::string::npos) << frame.output;
}

TEST(PseCliTest, BenchInferenceAndLearnerPrintTheirRatios) {
  const testing::CommandOutcome inf = RunPse({"bench", "inference", "--json", "--calls", "200"});
  ASSERT_EQ(inf.exit_code, 0) << inf.output;
  const std::string a = LastLine(inf.output);
  for (const char* key : {"eigen_us", "torch_us", "ratio_b1", "ratio_b32"}) EXPECT_GT(JsonNumber(a, key), 0.0) << key;
  EXPECT_LT(JsonNumber(a, "max_abs_diff"), 1e-5);
  const testing::CommandOutcome learn = RunPse({"bench", "learner", "--json", "--rounds", "1", "--config", testing::SourcePath("configs/navigation.pbtxt")}, milliseconds(120000));
  ASSERT_EQ(learn.exit_code, 0) << learn.output;
  const std::string b = LastLine(learn.output);
  EXPECT_GT(JsonNumber(b, "samples_per_s"), 0.0);
  // Timings are the bench's to judge (one noisy round here): the test checks what ran, not how fast.
  for (const char* key : {"pse_overhead", "pse_d4_overhead", "pse_one_element_overhead"}) {
    EXPECT_GT(JsonNumber(b, key), 0.0) << key << " in " << b;
  }
  // What runs: the shipped navigation config's pse replaces samples in place (no rows added), pse-d4
  // joins all seven of D4's copies.
  EXPECT_EQ(JsonNumber(b, "pse_copies"), 0.0);
  EXPECT_NE(b.find("\"pse_augment\": \"in_place\""), std::string::npos) << b;
  EXPECT_EQ(JsonNumber(b, "pse_d4_copies"), 7.0);
  // With one element alone in C1 the shipped config joins its copy (symmetry.join_at_most).
  EXPECT_EQ(JsonNumber(b, "pse_one_element_copies"), 1.0);
  EXPECT_EQ(JsonNumber(b, "env_steps"), 3200.0);
  EXPECT_GT(JsonNumber(b, "adam_step_us"), 0.0) << b;  // Both optimisers timed (the ratio is the bench's to judge).
  EXPECT_GT(JsonNumber(b, "flat_adam_step_us"), 0.0) << b;
}

TEST(PseCliTest, EvalMeasuresARandomPolicy) {
  const testing::CommandOutcome r = RunPse({"eval", "--random", "--task", "navigation", "--episodes", "1000", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double mean = JsonNumber(LastLine(r.output), "mean_return");
  EXPECT_NEAR(mean, -219.0, 5.0) << r.output;  // MPE's random floor; 1000 episodes read ±1.4 (1 σ) by chance.
  const testing::CommandOutcome both = RunPse({"eval", "--random", "--weights", "x.pb", "--task", "navigation"});
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.output.find("not both"), std::string::npos) << both.output;
}

TEST(PseCliTest, BenchTrainSplitsTheWallTime) {
  const testing::CommandOutcome r =
      RunPse({"bench", "train", "--config", testing::SourcePath("configs/tiny.pbtxt"), "--steps", "2000", "--json"},
             milliseconds(120000));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string j = LastLine(r.output);
  EXPECT_EQ(JsonNumber(j, "env_steps"), 2000.0) << j;
  for (const char* key : {"env_steps_per_s", "env_share", "inference_share", "update_share", "update_samples_per_s"}) {
    EXPECT_GT(JsonNumber(j, key), 0.0) << key << " in " << j;
  }
  const double shares = JsonNumber(j, "env_share") + JsonNumber(j, "inference_share") + JsonNumber(j, "update_share") +
                        JsonNumber(j, "other_share");
  EXPECT_NEAR(shares, 1.0, 1e-3) << j;
  EXPECT_GE(JsonNumber(j, "other_share"), -1e-3) << "the parts add up to more than the wall time: " << j;
}

TEST(PseCliTest, TrainWritesCsvAndCheckpointsAndResumes) {
  const std::string out = ::testing::TempDir() + "/cli-train";
  std::filesystem::remove_all(out);
  const std::string config = testing::SourcePath("configs/tiny.pbtxt");
  const testing::CommandOutcome first = RunPse({"train", "--config", config, "--steps", "200", "--out", out, "--d", "0.9"});
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("[train] it 4 |"), std::string::npos) << first.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/train.csv"));
  EXPECT_TRUE(std::filesystem::exists(out + "/checkpoints/ckpt-00000004.pb"));
  const testing::CommandOutcome again = RunPse({"train", "--config", config, "--steps", "300", "--d", "0.9", "--resume", out});
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("resumed from"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("6 iterations"), std::string::npos) << again.output;
  // pse eval takes a checkpoint as well as a pulled weights file.
  const testing::CommandOutcome eval = RunPse(
      {"eval", "--weights", out + "/checkpoints/ckpt-00000006.pb", "--task", "navigation", "--episodes", "2", "--json"});
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_LT(JsonNumber(LastLine(eval.output), "mean_return"), 0.0) << eval.output;
  const testing::CommandOutcome bad = RunPse({"train", "--steps", "10"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--config is required"), std::string::npos) << bad.output;
}

// --variant config trains the config as it is (navigation's own PSE: in
// place at scaled rates), as pse train without --variant does; pse-in-place
// is §13's definition (mappo's rates), which differs from the first update on.
TEST(PseCliTest, VariantConfigTrainsTheConfigsOwnSettings) {
  const std::string config = testing::SourcePath("configs/navigation.pbtxt");
  auto losses = [&](const std::vector<std::string>& variant, const std::string& name) {
    const std::string out = ::testing::TempDir() + "/cli-variant-" + name;
    std::filesystem::remove_all(out);
    std::vector<std::string> args = {"train", "--config", config, "--seed", "2", "--steps", "6400", "--out", out, "--quiet"};
    args.insert(args.end(), variant.begin(), variant.end());
    const testing::CommandOutcome r = RunPse(args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::ifstream csv(out + "/train.csv");
    std::string line, rows;
    std::getline(csv, line);  // The header.
    while (std::getline(csv, line)) {  // Iteration … clip_fraction: the 15 fields before the timings.
      size_t end = 0;
      for (int field = 0; field < 15 && end != std::string::npos; ++field) end = line.find(',', end + 1);
      rows += line.substr(0, end) + "\n";
    }
    return rows;
  };
  const std::string own = losses({}, "own"), config_variant = losses({"--variant", "config"}, "config");
  const std::string in_place = losses({"--variant", "pse-in-place"}, "in-place");
  ASSERT_EQ(std::count(own.begin(), own.end(), '\n'), 2) << own;
  EXPECT_EQ(config_variant, own);
  EXPECT_NE(in_place, own);
}

TEST(PseCliTest, ExperimentStartsAnInterruptedOffPolicyRunAgain) {
  // A QMIX run cut short after its last checkpoint (its final row lost): a resume would
  // start with an empty replay, so the grid trains it again from the start.
  const std::string out = ::testing::TempDir() + "/grid_offpolicy";
  const std::string run = out + "/baseline-l0-s1";
  std::filesystem::remove_all(out);
  const std::string config = testing::SourcePath("configs/navigation_qmix.pbtxt");
  const testing::CommandOutcome first =
      RunPse({"train", "--config", config, "--variant", "baseline", "--seed", "1", "--steps", "400", "--out", run, "--quiet"});
  ASSERT_EQ(first.exit_code, 0) << first.output;
  ASSERT_TRUE(std::filesystem::exists(run + "/checkpoints/ckpt-00000002.pb"));
  std::vector<std::string> lines;
  {
    std::ifstream in(run + "/train.csv");
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 3u);  // Header and two rounds of 8 × 25 steps.
  std::ofstream(run + "/train.csv") << lines[0] << "\n" << lines[1] << "\n";
  const testing::CommandOutcome grid = RunPse({"experiment", "--config", config, "--variants", "baseline", "--levels", "0",
                                               "--seeds", "1", "--steps", "400", "--out", out});
  ASSERT_EQ(grid.exit_code, 0) << grid.output;
  EXPECT_NE(grid.output.find("restarting " + run), std::string::npos) << grid.output;
  EXPECT_EQ(grid.output.find("resuming"), std::string::npos) << grid.output;
  std::ifstream in(run + "/train.csv");
  std::vector<std::string> again;
  for (std::string line; std::getline(in, line);) again.push_back(line);
  ASSERT_EQ(again.size(), 3u);
  // The same run as the uninterrupted one: iteration, env steps, episodes, return.
  auto head = [](const std::string& row) {
    size_t at = 0;
    for (int i = 0; i < 4; ++i) at = row.find(',', at) + 1;
    return row.substr(0, at);
  };
  EXPECT_EQ(head(again[1]), head(lines[1]));
  EXPECT_EQ(head(again[2]), head(lines[2]));
  EXPECT_EQ(again[2].substr(0, 6), "2,400,");
}

TEST(PseCliTest, ExperimentSummaryComparesEachVariantWithTheBaseline) {
  // Fabricated curves (columns as train.csv: iteration, env_steps, episodes, mean_return, …, wall_s):
  // the baseline climbs to −150, "pse" reaches −150 at half the steps and ends at −140; its
  // iterations take three times the wall time.
  const std::string out = ::testing::TempDir() + "/grid_summary";
  std::filesystem::remove_all(out);
  auto write = [&](const std::string& run, const std::vector<std::pair<int, double>>& rows, double seconds) {
    std::filesystem::create_directories(out + "/" + run);
    std::ofstream csv(out + "/" + run + "/train.csv");
    csv << "iteration,env_steps,episodes,mean_return,D,wall_s\n";
    int it = 0;
    for (const auto& [steps, ret] : rows) {
      ++it;
      csv << it << ',' << steps << ',' << 10 * it << ',' << ret << ",1," << seconds * it << "\n";  // 10 episodes an iteration.
    }
  };
  for (const char* seed : {"4", "5"}) {
    write(std::string("baseline-l0-s") + seed, {{100, -200}, {200, -180}, {300, -160}, {400, -150}}, 1);
    write(std::string("pse-l0-s") + seed, {{100, -180}, {200, -150}, {300, -145}, {400, -140}}, 3);
  }
  // pse experiment --replot of this grid, with `more` flags.
  auto replot = [&](std::vector<std::string> more) {
    std::vector<std::string> args = {"experiment", "--config", testing::SourcePath("configs/navigation.pbtxt"),
                                     "--variants", "baseline,pse", "--levels", "0", "--seeds", "2", "--first-seed", "4",
                                     "--out", out, "--replot"};
    args.insert(args.end(), more.begin(), more.end());
    return RunPse(args);
  };
  const testing::CommandOutcome r = replot({"--tuned-on", "1,2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--replot: 4 runs at 400 steps\n"), std::string::npos) << r.output;
  const std::string s = ReadWholeFile(out + "/summary.json").value_or("");
  const size_t pse = s.find("\"variant\": \"pse\"");
  ASSERT_NE(pse, std::string::npos) << s;
  const std::string cell = s.substr(pse, s.find("\"auc\"", pse) - pse);
  for (const char* want : {"\"seed_list\": [4, 5],", "\"final\": {\"mean\": -140, \"sd\": 0, \"n\": 2,",
                           "\"final_minus_baseline\": {\"mean\": 10, \"sd\": 0, \"n\": 2,", "\"steps_to_baseline_final\": 200,",
                           "\"steps_to_baseline_final_ratio\": 0.5,", "\"wall_to_baseline_final\": 6,",
                           "\"wall_to_baseline_final_ratio\": 1.5,"}) {
    EXPECT_NE(cell.find(want), std::string::npos) << want << " in " << cell;
  }
  EXPECT_NE(s.find("\"tuned_on_seeds\": [1, 2]"), std::string::npos) << s;
  EXPECT_NE(s.find("\"auc\": -153.75}", pse), std::string::npos) << s;

  // A run that stopped short of the grid's budget is left out and named; one trained past --steps is cut there.
  std::filesystem::remove_all(out + "/pse-l0-s5");
  write("pse-l0-s5", {{100, -180}, {200, -150}, {300, -145}}, 3);
  const testing::CommandOutcome cut = replot({"--steps", "300"});
  ASSERT_EQ(cut.exit_code, 0) << cut.output;
  EXPECT_NE(cut.output.find("--replot: 4 runs at 300 steps\n"), std::string::npos) << cut.output;
  const std::string rows = ReadWholeFile(out + "/summary.csv").value_or("");
  EXPECT_NE(rows.find("baseline,0,4,300,"), std::string::npos) << rows;  // Cut at 300.
  const testing::CommandOutcome short_run = replot({});
  ASSERT_EQ(short_run.exit_code, 0) << short_run.output;
  EXPECT_NE(short_run.output.find("--replot: 3 runs at 400 steps; left out, short of it: " + out + "/pse-l0-s5 (300 steps)"),
            std::string::npos) << short_run.output;
}

}  // namespace
}  // namespace pse
