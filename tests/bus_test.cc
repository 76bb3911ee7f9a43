// The bus within one process over real Cyclone DDS (loopback configuration);
// bus_batches_test.cc beside it: the learner's batch source on it.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <chrono>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "core/bus/wait_set.h"
#include "core/error.h"
#include "tests/util/messages.h"
#include "tests/util/test_util.h"

namespace pse::bus {
namespace {

using google::protobuf::util::MessageDifferencer;
using std::chrono::milliseconds;

template <typename Msg>
std::vector<Msg> TakeN(Subscriber<Msg>& sub, size_t n, milliseconds timeout) {
  std::vector<Msg> got;
  testing::WaitUntil(
      [&] {
        for (auto& m : sub.Take(milliseconds(20))) got.push_back(std::move(m));
        return got.size() >= n;
      },
      timeout);
  return got;
}

TEST(BusTest, TypedRoundTripKeepsEveryField) {
  Participant participant(testing::HermeticBusOptions("roundtrip"));
  Subscriber<proto::SymmetryEstimate> sub(participant, topics::kSymmetry);
  Publisher<proto::SymmetryEstimate> pub(participant, topics::kSymmetry);
  ASSERT_TRUE(pub.WaitForSubscribers(1, milliseconds(5000)));
  const proto::SymmetryEstimate sent = testing::ExampleSymmetryEstimate(3);
  ASSERT_TRUE(pub.Publish(sent));
  const auto got = TakeN(sub, 1, milliseconds(5000));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(MessageDifferencer::Equals(got[0], sent));
  EXPECT_EQ(participant.stats().received(topics::kSymmetry.name), 1u);
}

TEST(BusTest, RunsAreIsolatedByPartition) {
  bus::BusOptions mine = testing::HermeticBusOptions("isolated");
  bus::BusOptions other = mine;
  other.run_id += "-other";
  Participant a(mine), b(other);
  Subscriber<proto::SampleRequest> sub(a, topics::kSampleRequests);
  Publisher<proto::SampleRequest> foreign(b, topics::kSampleRequests);
  Publisher<proto::SampleRequest> own(a, topics::kSampleRequests);
  ASSERT_TRUE(own.WaitForSubscribers(1, milliseconds(5000)));
  EXPECT_FALSE(foreign.WaitForSubscribers(1, milliseconds(300)));  // Never matched.
  ASSERT_TRUE(foreign.Publish(testing::ExampleSampleRequest(1)));
  ASSERT_TRUE(own.Publish(testing::ExampleSampleRequest(2)));
  const auto got = TakeN(sub, 1, milliseconds(5000));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].request_id(), 2u);
  EXPECT_TRUE(sub.Take(milliseconds(200)).empty());
}

TEST(BusTest, BadSamplesAreDroppedCountedAndValidOnesStillArrive) {
  Participant participant(testing::HermeticBusOptions("drops"));
  const auto& run = participant.options().run_id;
  Subscriber<proto::TrajectoryChunk> sub(participant, topics::kTrajectories);
  RawPublisher raw(participant, topics::kTrajectories.name, topics::kTrajectories.profile);
  ASSERT_TRUE(raw.WaitForSubscribers(1, milliseconds(5000)));
  const std::string type = proto::TrajectoryChunk::descriptor()->full_name();
  const std::string valid = testing::ExampleChunk(0).SerializeAsString();
  const std::string garbage = "\xff\xff\xff\xff garbage that is no protobuf";
  auto write = [&](const std::string& r, const std::string& t, const std::string& bytes) {
    ASSERT_TRUE(raw.Write({r, t, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}));
  };
  write(run, type, valid);
  write(run, type, garbage);
  write(run, type, valid);
  write(run, "pse.proto.WeightsSnapshot", valid);
  write(run, type, valid);
  write("someone-else", type, valid);
  write(run, type, valid);
  const auto got = TakeN(sub, 4, milliseconds(5000));
  EXPECT_EQ(got.size(), 4u);
  const auto& topic = topics::kTrajectories.name;
  EXPECT_EQ(participant.stats().dropped(topic, drop_reason::kParseError), 1u);
  EXPECT_EQ(participant.stats().dropped(topic, drop_reason::kWrongType), 1u);
  EXPECT_EQ(participant.stats().dropped(topic, drop_reason::kForeignRun), 1u);
}

TEST(BusTest, LatestTopicGivesALateJoinerOnlyTheNewest) {
  Participant participant(testing::HermeticBusOptions("latest"));
  Publisher<proto::WeightsSnapshot> pub(participant, topics::kWeights);
  for (uint64_t v = 1; v <= 3; ++v) ASSERT_TRUE(pub.Publish(testing::ExampleWeights(v)));
  Subscriber<proto::WeightsSnapshot> late(participant, topics::kWeights);
  const auto got = TakeN(late, 1, milliseconds(5000));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].version(), 3u);
  EXPECT_TRUE(late.Take(milliseconds(200)).empty());
}

TEST(BusTest, WaitSetWakesOnAnyOfItsSubscribers) {
  Participant participant(testing::HermeticBusOptions("waitset"));
  Subscriber<proto::TrajectoryChunk> chunks(participant, topics::kTrajectories);
  Subscriber<proto::SampleRequest> requests(participant, topics::kSampleRequests);
  WaitSet any(participant);
  any.Add(chunks);
  any.Add(requests);
  Publisher<proto::SampleRequest> pub(participant, topics::kSampleRequests);
  ASSERT_TRUE(pub.WaitForSubscribers(1, milliseconds(5000)));
  EXPECT_FALSE(any.Wait(milliseconds(50)));  // Nothing on either.

  // A request wakes a wait that a chunk reader alone would have slept out.
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(pub.Publish(testing::ExampleSampleRequest(7)));
  EXPECT_TRUE(any.Wait(milliseconds(10000)));
  EXPECT_LT(std::chrono::steady_clock::now() - start, milliseconds(5000));
  EXPECT_TRUE(chunks.Take(milliseconds(0)).empty());
  // The subscriber's own wait still works beside the set's.
  const auto got = requests.Take(milliseconds(5000));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].request_id(), 7u);
  EXPECT_FALSE(any.Wait(milliseconds(50)));  // Taken: nothing left to wake on.
}

TEST(BusTest, BadDomainIsAClearError) {
  bus::BusOptions options = testing::HermeticBusOptions("domain");
  options.domain_id = 231;
  EXPECT_THROW(Participant{options}, pse::Error);
}

}  // namespace
}  // namespace pse::bus
