// The learner's batch source on a real bus (learner/bus_batches.h), against a
// replay played by the test: the matching batch is the one returned, a
// refusal throws the replay's reason, and an unanswered request is re-sent.
#include "learner/bus_batches.h"

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <thread>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "core/error.h"
#include "tests/util/test_util.h"

namespace pse::learner {
namespace {

using std::chrono::milliseconds;

proto::SampleBatch Answer(const proto::SampleRequest& r, const std::string& learner, uint64_t request_id) {
  proto::SampleBatch b;
  b.set_learner_id(learner);
  b.set_request_id(request_id);
  b.set_inserted_steps(r.request_id() * 1000);
  return b;
}

// A replay on its own thread: every request it takes is kept, and answered
// with what `answer` returns for it (in that order), for at most 20 s.
class FakeReplay {
 public:
  using AnswerFn = std::function<std::vector<proto::SampleBatch>(const proto::SampleRequest&)>;
  FakeReplay(bus::Participant& p, AnswerFn answer)
      : requests_(p, bus::topics::kSampleRequests), batches_(p, bus::topics::kSampleBatches), answer_(std::move(answer)) {
    thread_ = std::thread([this] { Run(); });
  }
  ~FakeReplay() {
    stop_ = true;
    thread_.join();
  }
  std::vector<proto::SampleRequest> seen() {
    std::lock_guard<std::mutex> lock(mu_);
    return seen_;
  }

 private:
  void Run() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    batches_.WaitForSubscribers(1, milliseconds(5000));
    while (!stop_ && std::chrono::steady_clock::now() < deadline) {
      for (const auto& r : requests_.Take(milliseconds(20))) {
        {
          std::lock_guard<std::mutex> lock(mu_);
          seen_.push_back(r);
        }
        for (const auto& b : answer_(r)) {
          if (!batches_.Publish(b)) ADD_FAILURE() << "fake replay: a batch timed out on the bus";
        }
      }
    }
  }

  bus::Subscriber<proto::SampleRequest> requests_;
  bus::Publisher<proto::SampleBatch> batches_;
  AnswerFn answer_;
  std::atomic<bool> stop_{false};
  std::mutex mu_;
  std::vector<proto::SampleRequest> seen_;
  std::thread thread_;
};

TEST(BusBatchesTest, TheBatchWithTheRequestsIdsIsReturnedAndOtherLearnersAndStaleOnesIgnored) {
  bus::Participant participant(testing::HermeticBusOptions("bus-batches-match"));
  FakeReplay replay(participant, [](const proto::SampleRequest& r) {
    proto::SampleBatch mine = Answer(r, r.learner_id(), r.request_id());
    mine.add_chunks()->set_chunk_seq(11);
    mine.add_chunks()->set_chunk_seq(12);
    proto::SampleBatch other = Answer(r, "learner-b", r.request_id()), stale = Answer(r, r.learner_id(), 0);
    other.add_chunks()->set_chunk_seq(21);
    stale.add_chunks()->set_chunk_seq(31);
    return std::vector<proto::SampleBatch>{other, stale, mine};  // One writer: they arrive in this order.
  });
  BusBatches batches(participant, "learner-a", /*all_fresh=*/true);
  const auto got = batches.Next(3200, 7, milliseconds(10000));
  ASSERT_TRUE(got.has_value());
  ASSERT_EQ(got->size(), 2u);
  EXPECT_EQ((*got)[0].chunk_seq(), 11u);
  EXPECT_EQ((*got)[1].chunk_seq(), 12u);
  const auto seen = replay.seen();
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen[0].learner_id(), "learner-a");
  EXPECT_EQ(seen[0].request_id(), 1u);
  EXPECT_EQ(seen[0].min_steps(), 3200u);
  EXPECT_EQ(seen[0].learner_version(), 7u);
  EXPECT_TRUE(seen[0].all_fresh());
  EXPECT_EQ(seen[0].episodes(), 0u);
  // Off-policy: whole episodes, and the table's step count.
  const auto episodes = batches.SampleEpisodes(32, 8, milliseconds(10000));
  ASSERT_TRUE(episodes.has_value());
  EXPECT_EQ(episodes->chunks.size(), 2u);
  EXPECT_EQ(episodes->inserted_steps, 2000u) << "request 2's";
  EXPECT_EQ(replay.seen().back().episodes(), 32u);
}

TEST(BusBatchesTest, ARefusalThrowsTheReplaysReasonForStepsAndForEpisodes) {
  bus::Participant participant(testing::HermeticBusOptions("bus-batches-refused"));
  FakeReplay replay(participant, [](const proto::SampleRequest& r) {
    proto::SampleBatch refused = Answer(r, r.learner_id(), r.request_id());
    refused.set_error(r.episodes() > 0 ? "asks for episodes" : "asks for env steps");
    return std::vector<proto::SampleBatch>{refused};
  });
  BusBatches batches(participant, "learner-a", /*all_fresh=*/false);
  for (const bool episodes : {false, true}) {
    try {
      if (episodes) {
        batches.SampleEpisodes(32, 0, milliseconds(10000));
      } else {
        batches.Next(3200, 0, milliseconds(10000));
      }
      ADD_FAILURE() << "a refused request must throw";
    } catch (const RequestRefused& e) {  // Its own type: the learner service stops on it.
      EXPECT_EQ(std::string(e.what()),
                std::string("the replay refused the sample request: asks for ") + (episodes ? "episodes" : "env steps"));
    }
  }
}

// The replay answers just after the learner stopped waiting: the learner's next
// call for the same keeps the request's id and takes that batch.
TEST(BusBatchesTest, ABatchThatArrivesAfterATimeoutIsTakenByTheNextCallForTheSame) {
  bus::Participant participant(testing::HermeticBusOptions("bus-batches-late"));
  std::atomic<int> answered{0};
  FakeReplay replay(participant, [&](const proto::SampleRequest& r) {
    if (answered++ > 0) return std::vector<proto::SampleBatch>{};  // Its re-sent copies: once is enough.
    std::this_thread::sleep_for(milliseconds(1500));               // Past the learner's 1-s wait.
    proto::SampleBatch late = Answer(r, r.learner_id(), r.request_id());
    late.add_chunks()->set_chunk_seq(41);
    return std::vector<proto::SampleBatch>{late};
  });
  BusBatches batches(participant, "learner-a", /*all_fresh=*/false);
  EXPECT_FALSE(batches.Next(3200, 5, milliseconds(1000)).has_value());
  const auto got = batches.Next(3200, 5, milliseconds(10000));
  ASSERT_TRUE(got.has_value());
  ASSERT_EQ(got->size(), 1u);
  EXPECT_EQ((*got)[0].chunk_seq(), 41u);
  for (const auto& r : replay.seen()) EXPECT_EQ(r.request_id(), 1u) << "one request, sent again";
  // Answered, the next call is a new request.
  EXPECT_FALSE(batches.Next(3200, 5, milliseconds(1200)).has_value());
  EXPECT_EQ(replay.seen().back().request_id(), 2u);
}

// A learner rank held elsewhere (a group barrier) after its wait timed out:
// the batch that came meanwhile is taken without asking again, which the
// replay, long after its serve, would take for a lost batch and serve twice.
TEST(BusBatchesTest, ABatchThatCameWhileTheLearnerWasBusyIsTakenWithoutAskingAgain) {
  bus::Participant participant(testing::HermeticBusOptions("bus-batches-busy"));
  std::atomic<int> answered{0};
  FakeReplay replay(participant, [&](const proto::SampleRequest& r) {
    if (answered++ > 0) return std::vector<proto::SampleBatch>{};
    std::this_thread::sleep_for(milliseconds(1200));  // Past the learner's 1-s wait.
    proto::SampleBatch late = Answer(r, r.learner_id(), r.request_id());
    late.add_chunks()->set_chunk_seq(51);
    return std::vector<proto::SampleBatch>{late};
  });
  BusBatches batches(participant, "learner-a", /*all_fresh=*/false);
  EXPECT_FALSE(batches.Next(3200, 5, milliseconds(1000)).has_value());
  std::this_thread::sleep_for(milliseconds(2000));  // Busy: the batch arrives, re-sends already sent are taken.
  const size_t asked = replay.seen().size();
  const auto got = batches.Next(3200, 5, milliseconds(10000));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ((*got)[0].chunk_seq(), 51u);
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(replay.seen().size(), asked) << "taken without asking again";
}

TEST(BusBatchesTest, AnUnansweredRequestIsResentEverySecondUntilTheTimeout) {
  bus::Participant participant(testing::HermeticBusOptions("bus-batches-resent"));
  FakeReplay replay(participant, [](const proto::SampleRequest&) { return std::vector<proto::SampleBatch>{}; });
  BusBatches batches(participant, "learner-a", /*all_fresh=*/false);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(batches.Next(100, 0, milliseconds(2500)).has_value());
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(2500));
  ASSERT_TRUE(testing::WaitUntil([&] { return replay.seen().size() >= 3; }, milliseconds(2000)));
  for (const auto& r : replay.seen()) EXPECT_EQ(r.request_id(), 1u) << "the same request, sent again";
  EXPECT_LE(replay.seen().size(), 4u) << "once a second, not in a spin";
}

}  // namespace
}  // namespace pse::learner
