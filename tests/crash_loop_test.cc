#include "core/crash_loop.h"

#include <gtest/gtest.h>

namespace pse {
namespace {

const std::string kRefused = "[error] learner: ckpt-00000009.pb belongs to run 'a'";

TEST(CrashLoopTest, TheSameQuickFailureBacksOffAndThenGivesUp) {
  CrashLoop loop;  // 10 s healthy, 5 in a row, 0.5 s doubling to 8 s.
  EXPECT_EQ(loop.OnExit(0.7, kRefused).value_or(-1), 0.0) << "the first: at once";
  EXPECT_EQ(loop.OnExit(0.7, kRefused).value_or(-1), 0.5);
  EXPECT_EQ(loop.OnExit(0.7, kRefused).value_or(-1), 1.0);
  EXPECT_EQ(loop.OnExit(0.7, kRefused).value_or(-1), 2.0);
  EXPECT_EQ(loop.failures_in_a_row(), 4);
  EXPECT_FALSE(loop.OnExit(0.7, kRefused).has_value()) << "the fifth in a row: give up";
}

TEST(CrashLoopTest, KillsLongRunsAndOtherErrorsStartTheCountAgain) {
  CrashLoopOptions o;
  o.give_up_after = 3;
  o.max_delay_s = 0.75;
  CrashLoop loop(o);
  EXPECT_EQ(loop.OnExit(1, kRefused).value_or(-1), 0.0);
  EXPECT_EQ(loop.OnExit(1, kRefused).value_or(-1), 0.5);
  EXPECT_EQ(loop.OnExit(60, kRefused).value_or(-1), 0.0) << "a minute of work: not a crash loop";
  EXPECT_EQ(loop.failures_in_a_row(), 0);
  EXPECT_EQ(loop.OnExit(1, kRefused).value_or(-1), 0.0);
  EXPECT_EQ(loop.OnExit(1, "[error] something else").value_or(-1), 0.0) << "another way: counted afresh";
  EXPECT_EQ(loop.failures_in_a_row(), 1);
  // Killed again and again within a second of starting (chaos): never given up on.
  for (int kill = 0; kill < 20; ++kill) EXPECT_EQ(loop.OnExit(0.5, "").value_or(-1), 0.0);
  EXPECT_EQ(loop.OnExit(1, kRefused).value_or(-1), 0.0);
  EXPECT_EQ(loop.OnExit(1, kRefused).value_or(-1), 0.5);
  EXPECT_EQ(loop.OnExit(1, kRefused).value_or(-1), -1) << "the third in a row with give_up_after 3";
}

}  // namespace
}  // namespace pse
