// The bus between two processes over loopback DDS: this test and bus_peer.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <chrono>
#include <map>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "core/process.h"
#include "tests/util/messages.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

using google::protobuf::util::MessageDifferencer;
using std::chrono::milliseconds;

class TwoProcessBusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    options_ = testing::HermeticBusOptions(info->name());
    participant_ = std::make_unique<bus::Participant>(options_);
  }

  // Starts bus_peer with `mode_args` on this test's run and domain.
  ChildProcess StartPeer(std::vector<std::string> mode_args) {
    std::vector<std::string> argv = {testing::BinaryPath("bus_peer")};
    argv.insert(argv.end(), mode_args.begin(), mode_args.end());
    argv.insert(argv.end(), {"--run", options_.run_id, "--domain", std::to_string(options_.domain_id)});
    return ChildProcess(argv, SpawnOptions::CapturingStdout());
  }

  template <typename Msg>
  void ExpectEchoed(const bus::Topic<Msg>& topic, const std::string& type, const std::vector<Msg>& sent) {
    ChildProcess peer = StartPeer({"echo", type, std::to_string(sent.size())});
    bus::Publisher<Msg> ping(*participant_, bus::Topic<Msg>{std::string(topic.name) + "_ping", topic.profile});
    bus::Subscriber<Msg> pong(*participant_, bus::Topic<Msg>{std::string(topic.name) + "_pong", topic.profile});
    ASSERT_TRUE(peer.WaitForLine("ready", milliseconds(20000)));
    ASSERT_TRUE(ping.WaitForSubscribers(1, milliseconds(20000)));
    std::vector<Msg> got;
    for (const Msg& m : sent) {
      ASSERT_TRUE(ping.Publish(m));
      // kLatest topics keep one sample: take each echo before sending the next.
      ASSERT_TRUE(testing::WaitUntil(
          [&] {
            for (auto& r : pong.Take(milliseconds(20))) got.push_back(std::move(r));
            return got.size() >= static_cast<size_t>(&m - &sent[0] + 1);
          },
          milliseconds(20000)));
    }
    ASSERT_EQ(got.size(), sent.size());
    for (size_t i = 0; i < sent.size(); ++i) {
      EXPECT_TRUE(MessageDifferencer::Equals(got[i], sent[i])) << type << " #" << i;
    }
    EXPECT_EQ(peer.Wait(milliseconds(20000)).value_or(-1), 0);
  }

  bus::BusOptions options_;
  std::unique_ptr<bus::Participant> participant_;
};

TEST_F(TwoProcessBusTest, TrajectoryChunkRoundTrip) {
  ExpectEchoed(bus::topics::kTrajectories, "TrajectoryChunk",
               {testing::ExampleChunk(1), testing::ExampleChunk(2), testing::ExampleChunk(3)});
}

TEST_F(TwoProcessBusTest, SampleRequestRoundTrip) {
  ExpectEchoed(bus::topics::kSampleRequests, "SampleRequest",
               {testing::ExampleSampleRequest(1), testing::ExampleSampleRequest(2)});
}

TEST_F(TwoProcessBusTest, SampleBatchRoundTrip) {
  ExpectEchoed(bus::topics::kSampleBatches, "SampleBatch", {testing::ExampleSampleBatch(1)});
}

TEST_F(TwoProcessBusTest, WeightsSnapshotRoundTrip) {
  ExpectEchoed(bus::topics::kWeights, "WeightsSnapshot",
               {testing::ExampleWeights(1), testing::ExampleWeights(2)});
}

TEST_F(TwoProcessBusTest, SymmetryEstimateRoundTrip) {
  ExpectEchoed(bus::topics::kSymmetry, "SymmetryEstimate",
               {testing::ExampleSymmetryEstimate(1), testing::ExampleSymmetryEstimate(2)});
}

TEST_F(TwoProcessBusTest, FourMegabyteWeightsArriveIntactAtALateJoiner) {
  constexpr size_t kBytes = 4 << 20;
  ChildProcess peer = StartPeer({"weights", "2", std::to_string(kBytes)});
  ASSERT_TRUE(peer.WaitForLine("published", milliseconds(30000)));
  // Joins only after both versions were written: TRANSIENT_LOCAL hands it the newest.
  bus::Subscriber<proto::WeightsSnapshot> late(*participant_, bus::topics::kWeights);
  std::optional<proto::WeightsSnapshot> got;
  ASSERT_TRUE(testing::WaitUntil([&] { return (got = late.TakeLatest(milliseconds(50))).has_value(); },
                                 milliseconds(20000)));
  EXPECT_EQ(got->version(), 2u);
  EXPECT_GE(got->ByteSizeLong(), kBytes);
  EXPECT_TRUE(MessageDifferencer::Equals(*got, testing::ExampleWeights(2, kBytes)));
  EXPECT_TRUE(late.Take(milliseconds(300)).empty()) << "version 1 must not be replayed";
  peer.Stop();
}

TEST_F(TwoProcessBusTest, TenThousandChunksBackToBackAllArriveInOrder) {
  constexpr int kChunks = 10000;
  bus::Subscriber<proto::TrajectoryChunk> sub(*participant_, bus::topics::kTrajectories);
  ChildProcess peer = StartPeer({"stream", std::to_string(kChunks)});
  ASSERT_TRUE(peer.WaitForLine("ready", milliseconds(20000)));
  std::map<std::string, uint64_t> next_seq;  // Per writer (actor id).
  int received = 0;
  bool in_order = true;
  testing::WaitUntil(
      [&] {
        for (const auto& chunk : sub.Take(milliseconds(20), 512)) {
          in_order &= chunk.chunk_seq() == next_seq[chunk.actor_id()]++;
          ++received;
        }
        return received >= kChunks;
      },
      milliseconds(90000));
  EXPECT_EQ(received, kChunks);
  EXPECT_TRUE(in_order);
  EXPECT_EQ(peer.Wait(milliseconds(20000)).value_or(-1), 0);
}

TEST_F(TwoProcessBusTest, GarbageFromAnotherProcessIsCountedAndValidMessagesArrive) {
  bus::Subscriber<proto::TrajectoryChunk> sub(*participant_, bus::topics::kTrajectories);
  ChildProcess peer = StartPeer({"garbage"});
  std::vector<uint64_t> seqs;
  testing::WaitUntil(
      [&] {
        for (const auto& chunk : sub.Take(milliseconds(20))) seqs.push_back(chunk.chunk_seq());
        return seqs.size() >= 4;
      },
      milliseconds(20000));
  EXPECT_EQ(seqs, (std::vector<uint64_t>{0, 1, 3, 5}));
  const auto& topic = bus::topics::kTrajectories.name;
  auto& stats = participant_->stats();
  EXPECT_EQ(stats.dropped(topic, bus::drop_reason::kParseError), 1u);
  EXPECT_EQ(stats.dropped(topic, bus::drop_reason::kWrongType), 2u);
  EXPECT_EQ(stats.dropped(topic, bus::drop_reason::kForeignRun), 1u);
  EXPECT_EQ(peer.Wait(milliseconds(20000)).value_or(-1), 0);
}

}  // namespace
}  // namespace pse
