// The learner loop with fakes: batches in, versioned weights out, checkpoints, resume.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <deque>
#include <filesystem>
#include <limits>

#include "actor/actor_loop.h"
#include "core/config/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "learner/checkpoint/checkpoint_files.h"
#include "learner/learner_loop.h"
#include "learner/learner_group.h"
#include "learner/mappo/warm_start.h"
#include "symmetry/schedule.h"
#include "tests/util/learner_ranks.h"
#include "tests/util/test_util.h"

namespace pse::learner {
namespace {

// Chunks come from a real actor loop fed with the learner's own weights.
class Pipe : public BatchSource, public WeightsSink, public SymmetryFeed, public actor::ChunkSink {
 public:
  std::optional<std::vector<proto::TrajectoryChunk>> Next(uint32_t min_steps, uint64_t,
                                                          std::chrono::milliseconds) override {
    uint32_t steps = 0;
    std::vector<proto::TrajectoryChunk> out;
    while (steps < min_steps && !chunks.empty()) {
      steps += chunks.front().num_steps();
      out.push_back(chunks.front());
      chunks.pop_front();
    }
    if (steps < min_steps) return std::nullopt;
    return out;
  }
  bool Publish(const proto::WeightsSnapshot& w) override {
    published.push_back(w.version());
    if (!accept_weights) return false;
    latest = w;
    return true;
  }
  std::optional<proto::SymmetryEstimate> Poll() override {
    auto e = estimate;
    estimate.reset();
    return e;
  }
  bool Send(const proto::TrajectoryChunk& c) override {
    chunks.push_back(c);
    return true;
  }
  std::deque<proto::TrajectoryChunk> chunks;
  std::vector<uint64_t> published;
  std::optional<proto::WeightsSnapshot> latest;
  std::optional<proto::SymmetryEstimate> estimate;
  bool accept_weights = true;  // False: the bus refuses (a publish timed out).
};

class ActorWeights : public actor::WeightsSource {
 public:
  explicit ActorWeights(Pipe* pipe) : pipe_(pipe) {}
  std::optional<proto::WeightsSnapshot> Poll() override { return pipe_->latest; }

 private:
  Pipe* pipe_;
};

// The tiny config, an empty checkpoint folder `name` and an actor that acts
// on what the learner publishes, its chunks in the pipe.
struct TinyLoopRig {
  explicit TinyLoopRig(const std::string& name)
      : config(config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"))),
        dir(::testing::TempDir() + "/" + name),
        actor_weights(&pipe),
        actor(actor::ActorOptionsFromConfig(config), &pipe, &actor_weights) {
    std::filesystem::remove_all(dir);
  }
  proto::ExperimentConfig config;
  std::string dir;
  Pipe pipe;
  ActorWeights actor_weights;
  actor::ActorLoop actor;
};

TEST(LearnerLoopTest, PublishesAVersionPerUpdateCheckpointsAndResumes) {
  TinyLoopRig rig("learner-loop");
  const proto::ExperimentConfig& config = rig.config;
  const std::string& dir = rig.dir;
  Pipe& pipe = rig.pipe;
  actor::ActorLoop& actor = rig.actor;
  {
    LearnerLoop loop(config, dir, &pipe, &pipe, &pipe);
    EXPECT_FALSE(loop.resumed());
    ASSERT_EQ(pipe.published, (std::vector<uint64_t>{0}));  // Weights at once, before any update.
    EXPECT_FALSE(loop.RunIteration(std::chrono::milliseconds(10)));  // No data yet.
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(actor.RunRound());
      ASSERT_TRUE(loop.RunIteration(std::chrono::milliseconds(10)));
    }
    EXPECT_EQ(pipe.published, (std::vector<uint64_t>{0, 1, 2, 3}));
    EXPECT_TRUE(loop.stats().using_fallback);
    // An estimate made when the quantifier had seen version 0: its λ are for
    // k = 0; the learner takes its D and computes λ for its own k = 3.
    proto::SymmetryEstimate e;
    e.set_d_mean(0.9);
    e.set_lambda_augment(0.9);
    e.set_lambda_loss(0.9);
    e.set_learner_iteration(0);
    e.set_regime(proto::C1_PARTIAL);
    pipe.estimate = e;
    ASSERT_TRUE(actor.RunRound());
    ASSERT_TRUE(loop.RunIteration(std::chrono::milliseconds(10)));
    EXPECT_FALSE(loop.stats().using_fallback);
    const symmetry::Lambdas own = symmetry::ComputeLambdas(symmetry::ScheduleFromConfig(config), 0.9, 3);
    ASSERT_LT(own.loss, 0.9);  // The schedule has decayed by k = 3: the two differ.
    EXPECT_DOUBLE_EQ(loop.stats().lambda_loss, own.loss);
    EXPECT_DOUBLE_EQ(loop.stats().lambda_augment, own.augment);
    EXPECT_EQ(actor.stats().policy_version, 3u);  // The actor ran on what the learner published.
    const uint64_t round = config.env().num_envs() * config.mappo().rollout_steps();
    EXPECT_EQ(loop.env_steps(), 4 * round);  // What total_env_steps budgets.
    // One more update: version 5, which checkpoint_every 2 skips; Finish writes it.
    ASSERT_TRUE(actor.RunRound());
    ASSERT_TRUE(loop.RunIteration(std::chrono::milliseconds(10)));
    ASSERT_FALSE(std::filesystem::exists(dir + "/ckpt-00000005.pb"));
    loop.Finish();
    EXPECT_TRUE(std::filesystem::exists(dir + "/ckpt-00000005.pb"));
  }
  // The final checkpoint is the newest: the count goes on from its steps.
  LearnerLoop restarted(config, dir, &pipe, &pipe, &pipe);
  EXPECT_TRUE(restarted.resumed());
  EXPECT_EQ(restarted.version(), 5u);
  EXPECT_EQ(pipe.published.back(), 5u);
  EXPECT_EQ(restarted.env_steps(), 5u * config.env().num_envs() * config.mappo().rollout_steps());
  // Another run pointed at the same folder refuses, naming both runs.
  proto::ExperimentConfig other = config;
  other.set_run_id("someone-else");
  try {
    LearnerLoop wrong(other, dir, &pipe, &pipe, &pipe);
    FAIL() << "resumed another run's checkpoint";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("belongs to run 'tiny'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'someone-else'"), std::string::npos) << e.what();
  }
}

// A finite batch whose behaviour log-probabilities overflow PPO's ratio
// (−1e30: a corrupt trajectory) passes the batch check; its non-finite actor
// steps are skipped, and the loop's count (what the service exports as
// pse_learner_skipped_steps_total) adds them up across updates. The batches
// here are acted with the learner's own version (lag 0): a lagged one would
// be re-anchored on the learner's policy and its weights truncated, and
// nothing would overflow.
TEST(LearnerLoopTest, SkippedOptimiserStepsAreCountedAcrossUpdates) {
  TinyLoopRig rig("learner-loop-skipped");
  LearnerLoop loop(rig.config, rig.dir, &rig.pipe, &rig.pipe, &rig.pipe);
  const auto corrupt_round = [&] {
    ASSERT_TRUE(rig.actor.RunRound());
    ASSERT_EQ(rig.pipe.chunks.front().policy_version(), loop.version());  // Lag 0.
    for (auto& c : rig.pipe.chunks) {
      for (int i = 0; i < c.log_probs_size(); ++i) c.set_log_probs(i, -1e30f);
    }
  };
  ASSERT_NO_FATAL_FAILURE(corrupt_round());
  ASSERT_TRUE(loop.RunIteration(std::chrono::milliseconds(10)));
  const uint64_t first = loop.stats().skipped_steps;
  // Every actor step (each epoch's minibatches) overflowed; the critic's did not.
  EXPECT_EQ(first, uint64_t{rig.config.mappo().ppo_epochs()} * rig.config.mappo().num_minibatches());
  EXPECT_EQ(static_cast<uint64_t>(loop.stats().last_update.skipped_steps), first);
  EXPECT_EQ(loop.stats().batches_rejected, 0u);  // Trained on, not refused.
  ASSERT_TRUE(rig.actor.RunRound());  // A clean one adds nothing.
  ASSERT_TRUE(loop.RunIteration(std::chrono::milliseconds(10)));
  EXPECT_EQ(loop.stats().skipped_steps, first);
  ASSERT_NO_FATAL_FAILURE(corrupt_round());
  ASSERT_TRUE(loop.RunIteration(std::chrono::milliseconds(10)));
  EXPECT_EQ(loop.stats().skipped_steps, 2 * first);
  EXPECT_EQ(loop.version(), 3u);  // Every update is a version, whatever it skipped.
}

// A learner killed while writing leaves ckpt-N.pb.tmp; a damaged disk, a
// ckpt-N.pb that does not parse. The next start takes the newest good one
// and names what it skipped.
TEST(CheckpointFilesTest, ResumeSkipsUnfinishedAndUnreadableCheckpoints) {
  const std::string dir = ::testing::TempDir() + "/ckpt-skip-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  proto::Checkpoint c;
  c.mutable_config()->set_run_id("skip");
  c.set_env_steps(4);
  WriteCheckpoint(dir, 4, c);
  c.set_env_steps(8);
  c.set_rng_state("flip-me: bytes a damaged disk may change");
  const std::string good = WriteCheckpoint(dir, 8, c);
  const std::string corrupt = dir + "/ckpt-00000012.pb";
  WriteFileAtomically(corrupt, std::string(300, '\xff'));
  const std::string unfinished = dir + "/ckpt-00000016.pb.tmp";
  WriteFileAtomically(unfinished, c.SerializeAsString().substr(0, 5));
  // What a power loss after an unflushed rename leaves: the name, no bytes.
  // Empty bytes parse as a message without a digest; they are not a legacy file.
  const std::string empty = dir + "/ckpt-00000020.pb";
  WriteFileAtomically(empty, "");
  try {
    ReadCheckpoint(empty);
    ADD_FAILURE() << "an empty checkpoint was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is empty"), std::string::npos) << e.what();
  }
  EXPECT_EQ(FindReadableCheckpoint(dir), good);
  EXPECT_TRUE(std::filesystem::exists(unfinished)) << "asking moves nothing";
  EXPECT_TRUE(std::filesystem::exists(corrupt));
  std::vector<std::string> skipped;
  EXPECT_EQ(NewestReadableCheckpoint(dir, &skipped), good);
  EXPECT_EQ(skipped, (std::vector<std::string>{unfinished, empty, corrupt}));
  EXPECT_FALSE(std::filesystem::exists(unfinished)) << "the unfinished write is cleared away";
  EXPECT_TRUE(std::filesystem::exists(corrupt + ".unreadable")) << "set aside, not deleted";
  EXPECT_EQ(ReadCheckpoint(good).env_steps(), 8u);
  EXPECT_EQ(NewestCheckpoint(dir), good) << "the set-aside file no longer counts";
  // A byte flipped on disk still parses; the digest catches it.
  std::string bytes = ReadWholeFile(good).value();
  ASSERT_NE(bytes.find("flip-me"), std::string::npos);
  bytes[bytes.find("flip-me")] = 'F';
  const std::string damaged = dir + "/ckpt-00000010.pb";
  WriteFileAtomically(damaged, bytes);
  proto::Checkpoint parsed;
  EXPECT_TRUE(parsed.ParseFromString(bytes));
  try {
    ReadCheckpoint(damaged);
    ADD_FAILURE() << "a damaged checkpoint was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("digest mismatch"), std::string::npos) << e.what();
  }
  skipped.clear();
  EXPECT_EQ(NewestReadableCheckpoint(dir, &skipped), good);
  EXPECT_EQ(skipped, (std::vector<std::string>{damaged}));
  PruneCheckpoints(dir, 1);
  EXPECT_FALSE(std::filesystem::exists(dir + "/ckpt-00000004.pb")) << "only the newest is kept";
  EXPECT_TRUE(std::filesystem::exists(good));
  // Only files that do not read: none counts.
  WriteFileAtomically(good, "");
  EXPECT_EQ(FindReadableCheckpoint(dir), "");
  EXPECT_EQ(FindReadableCheckpoint(dir + "/missing"), "");
}

// The start-up weights timed out on the bus: without them the actors make no
// data, and without data no update would publish again.
TEST(LearnerLoopTest, WeightsThatDidNotGoOutAreSentAgainWhileTheLearnerWaits) {
  TinyLoopRig rig("learner-loop-unsent");
  rig.pipe.accept_weights = false;
  LearnerLoop loop(rig.config, rig.dir, &rig.pipe, &rig.pipe, &rig.pipe);
  EXPECT_FALSE(loop.RunIteration(std::chrono::milliseconds(10)));
  EXPECT_FALSE(rig.actor.RunRound()) << "no policy yet";
  rig.pipe.accept_weights = true;
  EXPECT_FALSE(loop.RunIteration(std::chrono::milliseconds(10)));
  EXPECT_EQ(rig.pipe.published, (std::vector<uint64_t>{0, 0, 0}));
  EXPECT_FALSE(loop.RunIteration(std::chrono::milliseconds(10)));
  EXPECT_EQ(rig.pipe.published.size(), 3u) << "once out, not sent again";
  EXPECT_TRUE(rig.actor.RunRound());
  EXPECT_TRUE(loop.RunIteration(std::chrono::milliseconds(10)));
}

// A write that fails (the rename: a folder holds the name; the write: the
// file-size limit) leaves no .tmp behind: on a full disk each would keep the
// space the next try needs.
TEST(CheckpointFilesTest, AWriteThatFailsLeavesNoTemporaryFileBehind) {
  const std::string dir = ::testing::TempDir() + "/atomic-write";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/ckpt-00000001.pb");
  WriteFileAtomically(dir + "/ckpt-00000001.pb/held", "x");
  EXPECT_THROW(WriteFileAtomically(dir + "/ckpt-00000001.pb", "bytes"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/ckpt-00000001.pb.tmp"));
  EXPECT_THROW(WriteFileAtomically(dir + "/no-such-folder/ckpt.pb", "bytes"), Error);
  // A write the disk cuts short (here the file-size limit: write() fails with
  // EFBIG once SIGXFSZ is ignored) throws, leaves no .tmp and the old file.
  const std::string kept = dir + "/ckpt-00000002.pb";
  WriteFileAtomically(kept, "old");
  std::string what;
  {
    // The limit and the signal are the whole test binary's: put back on every way out.
    struct FileSizeLimit {
      rlimit before{};
      void (*handler)(int) = SIG_DFL;
      bool set = false;
      explicit FileSizeLimit(rlim_t bytes) {
        if (::getrlimit(RLIMIT_FSIZE, &before) != 0) return;
        handler = std::signal(SIGXFSZ, SIG_IGN);
        rlimit small = before;
        small.rlim_cur = bytes;
        set = ::setrlimit(RLIMIT_FSIZE, &small) == 0;
      }
      ~FileSizeLimit() {
        ::setrlimit(RLIMIT_FSIZE, &before);
        std::signal(SIGXFSZ, handler);
      }
    } limit(4096);
    ASSERT_TRUE(limit.set);
    try {
      WriteFileAtomically(kept, std::string(64 * 1024, 'n'));
    } catch (const Error& e) {
      what = e.what();
    }
  }
  EXPECT_NE(what.find("cannot write " + kept + ".tmp: File too large"), std::string::npos)
      << "a short write must throw, naming the file and the cause: " << what;
  EXPECT_FALSE(std::filesystem::exists(kept + ".tmp"));
  EXPECT_EQ(ReadWholeFile(kept).value_or(""), "old");
  std::filesystem::remove_all(dir);
}

TEST(LearnerLoopTest, AMalformedBatchIsDroppedAndTheLearnerGoesOn) {
  TinyLoopRig rig("learner-loop-bad");
  LearnerLoop loop(rig.config, rig.dir, &rig.pipe, &rig.pipe, &rig.pipe);
  proto::TrajectoryChunk bad;
  bad.set_num_steps(100);  // Claims steps, carries nothing.
  rig.pipe.chunks.push_back(bad);
  EXPECT_FALSE(loop.RunIteration(std::chrono::milliseconds(10)));
  EXPECT_EQ(loop.stats().batches_rejected, 1u);
  EXPECT_EQ(loop.version(), 0u);
}

// Two data-parallel ranks; rank 1's first batch holds a NaN reward. Rank 1
// drops and counts it, both skip that iteration in agreement (rank 0 keeps
// its batch), the group does not break, and both train on to equal weights.
TEST(LearnerLoopTest, ANaNBatchOnOneRankIsSkippedByEveryRankAndTheGroupGoesOn) {
  proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  const std::string dir = ::testing::TempDir() + "/learner-loop-nan-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  // Chunks of version 0, two per actor round (one per env, 25 steps: one rank's share).
  Pipe source;
  {
    LearnerLoop publisher(config, dir + "/source", &source, &source, &source);
  }
  ActorWeights actor_weights(&source);
  actor::ActorOptions options = actor::ActorOptionsFromConfig(config);
  options.max_rounds_per_version = 0;  // Three rounds on version 0 (no learner paces this actor).
  actor::ActorLoop actor(options, &source, &actor_weights);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(actor.RunRound());
  std::vector<Pipe> pipes(2);
  for (size_t i = 0; !source.chunks.empty(); ++i, source.chunks.pop_front()) {
    pipes[i % 2].chunks.push_back(source.chunks.front());
  }
  ASSERT_EQ(pipes[1].chunks.size(), 3u);
  ASSERT_GT(pipes[1].chunks.front().rewards_size(), 2);
  pipes[1].chunks.front().set_rewards(2, std::numeric_limits<float>::quiet_NaN());
  std::vector<LearnerLoopStats> stats(2);
  std::vector<uint64_t> versions(2);
  std::vector<double> checksums(2);
  std::vector<std::vector<bool>> trained(2);
  testing::OnRanks(2, [&](int rank, LearnerGroup& group) {
    Pipe& pipe = pipes[static_cast<size_t>(rank)];
    LearnerLoop loop(config, dir + "/rank-" + std::to_string(rank), &pipe, &pipe, &pipe, &group);
    for (int i = 0; i < 3; ++i) trained[static_cast<size_t>(rank)].push_back(loop.RunIteration(std::chrono::milliseconds(200)));
    stats[static_cast<size_t>(rank)] = loop.stats();
    versions[static_cast<size_t>(rank)] = loop.version();
    checksums[static_cast<size_t>(rank)] = loop.WeightsChecksum();
  });
  // Iteration 1 skipped on both; 2 and 3 train (rank 0 first on the batch it kept).
  const std::vector<bool> expected{false, true, true};
  EXPECT_EQ(trained[0], expected);
  EXPECT_EQ(trained[1], expected);
  EXPECT_EQ(stats[0].batches_rejected, 0u);
  EXPECT_EQ(stats[1].batches_rejected, 1u);
  EXPECT_EQ(versions[0], 2u);
  EXPECT_EQ(versions[1], 2u);
  EXPECT_EQ(checksums[0], checksums[1]) << "the ranks' weights differ";
  // Rank 0 trained on its first two chunks (the one it kept, then the next): its third waits, none lost.
  EXPECT_EQ(pipes[0].chunks.size(), 1u);
  EXPECT_TRUE(pipes[1].chunks.empty());
}

// A fresh group warm-starts on every rank, not on rank 0 alone while the others
// wait in one collective (they gave up after learner_group_timeout_s, 30 s; the
// shipped formation change imitates for minutes); a resumed one on none.
TEST(LearnerLoopTest, EveryRankOfAFreshGroupWarmStartsAndNoneOfAResumedOne) {
  proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  config.mutable_mappo()->mutable_warm_start()->set_iterations(2);
  config.mutable_mappo()->mutable_warm_start()->set_epochs(1);
  const std::string dir = ::testing::TempDir() + "/learner-loop-warm-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  for (const bool resume : {false, true}) {
    std::vector<Pipe> pipes(2);
    std::vector<int> imitated(2, 0);
    std::vector<double> checksums(2);
    std::vector<uint64_t> steps(2);
    std::vector<int> resumed(2, -1);
    testing::OnRanks(2, [&](int rank, LearnerGroup& group) {
      Pipe& pipe = pipes[static_cast<size_t>(rank)];
      LearnerLoop loop(config, dir + "/rank-" + std::to_string(rank), &pipe, &pipe, &pipe, &group,
                       [&](const WarmStartSummary&) { ++imitated[static_cast<size_t>(rank)]; });
      resumed[static_cast<size_t>(rank)] = loop.resumed() ? 1 : 0;
      if (!resume && rank == 0) loop.Finish();  // A checkpoint for the second pass to resume from.
      checksums[static_cast<size_t>(rank)] = loop.WeightsChecksum();
      steps[static_cast<size_t>(rank)] = loop.env_steps();
    });
    EXPECT_EQ(imitated[0], resume ? 0 : 2) << "resume " << resume;
    EXPECT_EQ(imitated[1], resume ? 0 : 2) << "rank 1 imitates too; resume " << resume;
    // Rank 1 read no checkpoint but resumed rank 0's (at version 0: the warm start's) all the same.
    EXPECT_EQ(resumed[0], resume ? 1 : 0);
    EXPECT_EQ(resumed[1], resumed[0]);
    EXPECT_EQ(checksums[0], checksums[1]) << "both hold rank 0's state";
    EXPECT_EQ(steps[0], 100u) << "2 iterations × 2 envs × 25 steps";
    EXPECT_EQ(steps[1], steps[0]);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pse::learner
