// The on-policy replay's flow control (replay/actor_credit.h): grants cover
// what learners wait for and the prefetch, go to the actor that owes least,
// survive lost and reordered messages, restarts on either side, and dead actors.
#include "replay/actor_credit.h"

#include <gtest/gtest.h>

namespace pse::replay {
namespace {

using Clock = CreditPlanner::Clock;
using std::chrono::milliseconds;

proto::CreditRequest Request(const std::string& actor, uint64_t incarnation, uint64_t done, uint32_t round_steps = 100) {
  proto::CreditRequest r;
  r.set_run_id("r");
  r.set_actor_id(actor);
  r.set_incarnation(incarnation);
  r.set_rounds_done(done);
  r.set_round_steps(round_steps);
  return r;
}

uint64_t Allowed(const CreditPlanner& credit, const std::string& actor) {
  const proto::ActorCredit grants = credit.Grants();
  for (const auto& g : grants.grants()) {
    if (g.actor_id() == actor) return g.rounds_allowed();
  }
  return 0;
}

CreditPlanner Planner() {
  CreditOptions o;
  o.run_id = "r";
  o.actor_timeout = milliseconds(1000);
  return CreditPlanner(o);
}

// The defaults' timeout, and losses written off after 2 s of standstill.
CreditPlanner SettlingPlanner() {
  CreditOptions o;
  o.run_id = "r";
  o.settle_after = milliseconds(2000);
  return CreditPlanner(o);
}

TEST(CreditPlannerTest, GrantsWhatIsWantedAndNoMoreInTurn) {
  CreditPlanner credit = Planner();
  const auto t = Clock::now();
  EXPECT_FALSE(credit.Plan(0, 300, t)) << "no actor known: nothing to grant";
  credit.OnRequest(Request("a", 1, 0), t);
  credit.OnRequest(Request("b", 2, 0), t);
  EXPECT_TRUE(credit.Plan(0, 300, t));
  // 300 steps wanted, rounds of 100: three rounds, shared in turn (a, b, a).
  EXPECT_EQ(Allowed(credit, "a") + Allowed(credit, "b"), 3u);
  EXPECT_EQ(Allowed(credit, "a"), 2u);
  EXPECT_EQ(credit.stats(t).outstanding_steps, 300u);
  EXPECT_FALSE(credit.Plan(0, 300, t)) << "what is owed already covers it";
  // a's first round arrives and is queued: still covered.
  credit.OnChunk("a", 1, 50, t);
  credit.OnChunk("a", 1, 50, t);
  EXPECT_FALSE(credit.Plan(100, 300, t));
  // The learner took it: one round is missing again, and b (owing 100, as a does) was granted longer ago.
  EXPECT_TRUE(credit.Plan(0, 300, t));
  EXPECT_EQ(Allowed(credit, "b"), 2u);
  EXPECT_EQ(credit.stats(t).rounds_granted, 4u);
}

TEST(CreditPlannerTest, AReportThatOvertakesItsChunksCausesNoSecondGrant) {
  CreditPlanner credit = Planner();
  const auto t = Clock::now();
  credit.OnRequest(Request("a", 1, 0), t);
  ASSERT_TRUE(credit.Plan(0, 100, t));
  credit.OnRequest(Request("a", 1, 1), t);  // "Done", but its chunks are still on the way.
  EXPECT_FALSE(credit.Plan(0, 100, t)) << "owed until its steps arrive";
  credit.OnChunk("a", 1, 100, t);
  EXPECT_FALSE(credit.Plan(100, 100, t));
  EXPECT_EQ(Allowed(credit, "a"), 1u);
}

TEST(CreditPlannerTest, StepsReportedDoneButNeverArrivedAreWrittenOffOnceTheReportIsOld) {
  CreditPlanner credit = SettlingPlanner();
  auto t = Clock::now();
  credit.OnRequest(Request("a", 1, 0), t);
  ASSERT_TRUE(credit.Plan(0, 200, t));
  credit.OnChunk("a", 1, 100, t);  // Round 1 arrived (and was taken); round 2's chunks were lost.
  // It reports both rounds done and waits, re-reporting every 250 ms.
  for (int i = 0; i < 8; ++i) {
    credit.OnRequest(Request("a", 1, 2), t);
    EXPECT_FALSE(credit.Plan(0, 100, t)) << "owed while the loss may still be a chunk on its way, at " << 250 * i << " ms";
    t += milliseconds(250);
  }
  credit.OnRequest(Request("a", 1, 2), t);  // 2 s after the report that said 2.
  EXPECT_EQ(credit.stats(t).written_off_steps, 100u);
  EXPECT_EQ(credit.stats(t).outstanding_steps, 0u);
  EXPECT_TRUE(credit.Plan(0, 100, t));
  EXPECT_EQ(Allowed(credit, "a"), 3u);
  // The lost chunk turns up after all: already settled, so no grant rides on it twice.
  credit.OnChunk("a", 1, 100, t);
  EXPECT_EQ(credit.stats(t).outstanding_steps, 100u);
  EXPECT_FALSE(credit.Plan(0, 100, t));
  // Its third round. (Had its report overtaken its chunk, the late one would
  // have stood in for that chunk until it came: a round's over-grant, once.)
  credit.OnChunk("a", 1, 100, t);
  credit.OnRequest(Request("a", 1, 3), t);
  EXPECT_EQ(credit.stats(t).outstanding_steps, 0u);
  EXPECT_EQ(credit.stats(t).written_off_steps, 100u);
}

TEST(CreditPlannerTest, AWrittenOffLossIsNotOwedAgainInLaterRounds) {
  CreditPlanner credit = SettlingPlanner();
  auto t = Clock::now();
  credit.OnRequest(Request("a", 1, 0), t);
  ASSERT_TRUE(credit.Plan(0, 100, t));
  credit.OnRequest(Request("a", 1, 1), t);  // Its one round's chunks were all lost.
  for (int i = 0; i < 8; ++i) credit.OnRequest(Request("a", 1, 1), t += milliseconds(250));
  ASSERT_EQ(credit.stats(t).written_off_steps, 100u);
  // Five more rounds, each granted, stepped, reported and delivered.
  for (uint64_t round = 2; round <= 6; ++round) {
    ASSERT_TRUE(credit.Plan(0, 100, t)) << "round " << round;
    credit.OnRequest(Request("a", 1, round), t += milliseconds(100));
    EXPECT_EQ(credit.stats(t).outstanding_steps, 100u) << "its chunks are on the way";
    credit.OnChunk("a", 1, 100, t += milliseconds(10));
    EXPECT_EQ(credit.stats(t).outstanding_steps, 0u) << "round " << round << ": the old loss is not owed again";
    EXPECT_FALSE(credit.Plan(100, 100, t));
  }
  EXPECT_EQ(credit.stats(t).written_off_steps, 100u);
  EXPECT_EQ(Allowed(credit, "a"), 6u);
}

TEST(CreditPlannerTest, AReplayLoopThatStalledStartsTheWaitAgain) {
  CreditPlanner credit = SettlingPlanner();
  auto t = Clock::now();
  credit.OnRequest(Request("a", 1, 0), t);
  ASSERT_TRUE(credit.Plan(0, 100, t));
  credit.OnRequest(Request("a", 1, 1), t);
  // The loop was stuck for 5 s (a batch the bus would not take): the reports queued meanwhile
  // are read at once, the chunks sent before them may still be queued behind them.
  t += milliseconds(5000);
  for (int i = 0; i < 20; ++i) credit.OnRequest(Request("a", 1, 1), t);
  EXPECT_EQ(credit.stats(t).written_off_steps, 0u);
  EXPECT_EQ(credit.stats(t).settle_restarts, 1u) << "counted, where an operator sees it";
  credit.OnChunk("a", 1, 100, t + milliseconds(5));
  for (int i = 0; i < 10; ++i) credit.OnRequest(Request("a", 1, 1), t += milliseconds(250));
  EXPECT_EQ(credit.stats(t).written_off_steps, 0u) << "nothing was lost";
  EXPECT_EQ(credit.stats(t).outstanding_steps, 0u);
}

TEST(CreditPlannerTest, AnActorStillSteppingIsSettledOnlyOnceItWaits) {
  CreditPlanner credit = SettlingPlanner();
  auto t = Clock::now();
  credit.OnRequest(Request("a", 1, 0), t);
  ASSERT_TRUE(credit.Plan(0, 800, t));
  // A round every 500 ms, each report ahead of its chunks; the first round's chunks were lost.
  for (uint64_t done = 1; done <= 8; ++done) {
    t += milliseconds(500);
    credit.OnRequest(Request("a", 1, done), t);
    if (done > 1) credit.OnChunk("a", 1, 100, t + milliseconds(20));
  }
  EXPECT_EQ(credit.stats(t).written_off_steps, 0u) << "nothing written off while its count moves";
  EXPECT_EQ(credit.stats(t).outstanding_steps, 100u) << "the loss makes it look indebted meanwhile";
  for (int i = 0; i < 8; ++i) credit.OnRequest(Request("a", 1, 8), t += milliseconds(250));  // Out of credit, it waits.
  EXPECT_EQ(credit.stats(t).written_off_steps, 100u);
  EXPECT_EQ(credit.stats(t).outstanding_steps, 0u);
}

TEST(CreditPlannerTest, RestartsOnEitherSideStartAfresh) {
  CreditPlanner credit = Planner();
  const auto t = Clock::now();
  credit.OnRequest(Request("a", 1, 0), t);
  ASSERT_TRUE(credit.Plan(0, 200, t));
  EXPECT_EQ(Allowed(credit, "a"), 2u);
  // The actor restarted (a new incarnation) before it sent anything: its old grant is void.
  credit.OnRequest(Request("a", 7, 0), t);
  EXPECT_EQ(Allowed(credit, "a"), 0u);
  EXPECT_TRUE(credit.Plan(0, 200, t));
  EXPECT_EQ(Allowed(credit, "a"), 2u);
  EXPECT_EQ(credit.Grants().grants(0).incarnation(), 7u);
  // Chunks its predecessor sent before it died arrive now: they pay none of the new one's debt.
  credit.OnChunk("a", 1, 100, t);
  EXPECT_EQ(credit.stats(t).outstanding_steps, 200u);
  credit.OnChunk("a", 7, 100, t);
  EXPECT_EQ(credit.stats(t).outstanding_steps, 100u);
  credit.OnChunk("a", 0, 100, t);
  EXPECT_EQ(credit.stats(t).outstanding_steps, 0u) << "an unstamped chunk counts for the current incarnation";
  // A replay that restarted learns from the report what the actor already did.
  CreditPlanner fresh = Planner();
  fresh.OnRequest(Request("a", 7, 12), t);
  EXPECT_EQ(Allowed(fresh, "a"), 12u);
  EXPECT_EQ(fresh.stats(t).outstanding_steps, 0u);
  EXPECT_TRUE(fresh.Plan(0, 100, t));
  EXPECT_EQ(Allowed(fresh, "a"), 13u);
}

TEST(CreditPlannerTest, ASilentActorsRoundsGoToOthersAndLongGoneOnesAreForgotten) {
  CreditPlanner credit = Planner();
  const auto t = Clock::now();
  credit.OnRequest(Request("a", 1, 0), t);
  ASSERT_TRUE(credit.Plan(0, 100, t));
  EXPECT_EQ(Allowed(credit, "a"), 1u);
  // b keeps talking; a died with its round owed.
  const auto later = t + milliseconds(1500);
  credit.OnRequest(Request("b", 2, 0), later);
  EXPECT_EQ(credit.stats(later).actors_live, 1u);
  EXPECT_TRUE(credit.Plan(0, 100, later));
  EXPECT_EQ(Allowed(credit, "b"), 1u) << "a's round went to b";
  EXPECT_EQ(credit.FleetRoundSteps(later), 100u);
  const auto much_later = t + milliseconds(5000);
  credit.OnRequest(Request("b", 2, 1), much_later);
  credit.OnChunk("b", 2, 100, much_later);
  credit.Plan(100, 100, much_later);
  EXPECT_EQ(credit.Grants().grants_size(), 1) << "a is forgotten";
  // Chunks of an actor credit does not know (not paced) are harmless.
  credit.OnChunk("stranger", 9, 1000, much_later);
  credit.Plan(100, 100, much_later);
  EXPECT_EQ(credit.Grants().grants_size(), 1) << "no actor made of its chunks";
  EXPECT_EQ(Allowed(credit, "b"), 1u) << "b's plan as before";
}

TEST(CreditPlannerTest, AnActorWithoutARoundSizeIsNeverGranted) {
  CreditPlanner credit = Planner();
  const auto t = Clock::now();
  credit.OnRequest(Request("a", 1, 0, /*round_steps=*/0), t);
  EXPECT_FALSE(credit.Plan(0, 100, t)) << "and the planner does not loop forever";
}

}  // namespace
}  // namespace pse::replay
