#include "core/worker_thread.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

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

TEST(WorkerThreadTest, TasksRunOneAfterAnotherInTheOrderStarted) {
  WorkerThread worker;
  std::vector<int> ran;  // Written by the worker only, read after Wait.
  for (int i = 0; i < 5; ++i) worker.Start([&, i] { ran.push_back(i); });
  worker.Wait();
  EXPECT_EQ(ran, (std::vector<int>{0, 1, 2, 3, 4}));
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

TEST(RunSideBySideTest, RunsBothHalvesOnTwoThreads) {
  WorkerThread worker;
  std::thread::id there_on, here_on;
  RunSideBySide(&worker, [&] { there_on = std::this_thread::get_id(); }, [&] { here_on = std::this_thread::get_id(); });
  EXPECT_EQ(here_on, std::this_thread::get_id());
  EXPECT_NE(there_on, std::thread::id{});
  EXPECT_NE(there_on, here_on);
  // Without a worker both run on the caller.
  RunSideBySide(nullptr, [&] { there_on = std::this_thread::get_id(); }, [&] { here_on = std::this_thread::get_id(); });
  EXPECT_EQ(there_on, std::this_thread::get_id());
}

TEST(RunSideBySideTest, AThrowingHalfWaitsForTheOtherBeforeItIsRethrown) {
  WorkerThread worker;
  std::atomic<bool> there_finished{false};
  try {
    RunSideBySide(
        &worker,
        [&] {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          there_finished = true;
        },
        [] { throw std::runtime_error("actor pass failed"); });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "actor pass failed");
    EXPECT_TRUE(there_finished.load());  // Whatever the worker's half borrowed was still alive.
  }
  // The worker's own failure comes out too, and leaves the worker usable.
  EXPECT_THROW(RunSideBySide(&worker, [] { throw std::runtime_error("critic"); }, [] {}), std::runtime_error);
  bool ran = false;
  RunSideBySide(&worker, [&] { ran = true; }, [] {});
  EXPECT_TRUE(ran);
}

}  // namespace
}  // namespace pse
