#include "core/worker_thread.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace pse {
namespace {

TEST(WorkerThreadTest, RunsEachTaskOnItsOwnThreadAndWaitSeesItsEffects) {
  WorkerThread worker;
  std::thread::id ran_on;
  int sum = 0;
  for (int i = 1; i <= 100; ++i) {
    worker.Start([&, i] {
      ran_on = std::this_thread::get_id();
      sum += i;  // Unsynchronised on purpose: Wait must order it before the read below.
    });
    worker.Wait();
    EXPECT_EQ(sum, i * (i + 1) / 2);
  }
  EXPECT_NE(ran_on, std::this_thread::get_id());
}

TEST(WorkerThreadTest, StartWaitsForTheTaskBeforeIt) {
  WorkerThread worker;
  std::atomic<int> running{0}, most{0};
  auto task = [&] {
    most = std::max(most.load(), ++running);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    --running;
  };
  for (int i = 0; i < 5; ++i) worker.Start(task);
  worker.Wait();
  EXPECT_EQ(most.load(), 1);
  EXPECT_EQ(running.load(), 0);
}

TEST(WorkerThreadTest, ATaskThatThrowsRethrowsInWaitOnceAndTheWorkerGoesOn) {
  WorkerThread worker;
  worker.Start([] { throw std::runtime_error("critic pass failed"); });
  EXPECT_THROW(
      {
        try {
          worker.Wait();
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "critic pass failed");
          throw;
        }
      },
      std::runtime_error);
  worker.Wait();  // Reported once.
  bool ran = false;
  worker.Start([&] { ran = true; });
  worker.Wait();
  EXPECT_TRUE(ran);
}

TEST(WorkerThreadTest, DestructionRunsAStartedTaskToItsEnd) {
  std::atomic<bool> finished{false};
  {
    WorkerThread worker;
    worker.Start([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      finished = true;
    });
  }
  EXPECT_TRUE(finished.load());
}

}  // namespace
}  // namespace pse
