// Data-parallel learner ranks as threads of one test process, each with its
// own c10d process group, joined through a TCPStore on a free loopback port.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "core/free_port.h"
#include "learner/learner_group.h"

namespace pse::testing {

inline learner::LearnerGroupOptions RankOptions(int rank, int size, uint16_t port) {
  learner::LearnerGroupOptions o;
  o.rank = rank;
  o.size = size;
  o.port = port;
  o.timeout = std::chrono::seconds(30);
  return o;
}

// Runs body(rank, group) on `size` ranks at once, waits for all of them, and
// fails the test with each rank's exception, if any.
inline void OnRanks(int size, const std::function<void(int, learner::LearnerGroup&)>& body) {
  const uint16_t port = FreeLoopbackPort();
  ASSERT_NE(port, 0);
  std::vector<std::thread> threads;
  std::vector<std::string> failures(static_cast<size_t>(size));
  for (int r = 0; r < size; ++r) {
    threads.emplace_back([&, r] {
      try {
        auto group = learner::LearnerGroup::Join(RankOptions(r, size, port));
        body(r, *group);
      } catch (const std::exception& e) {
        failures[static_cast<size_t>(r)] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int r = 0; r < size; ++r) EXPECT_EQ(failures[static_cast<size_t>(r)], "") << "rank " << r;
}

}  // namespace pse::testing
