#include "robot/ros2_endpoints.h"

#include <memory>
#include <vector>

#include "core/error.h"

namespace pse::robot {
namespace {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};

std::unique_ptr<dds_qos_t, QosDeleter> MakeQos(Ros2Qos profile) {
  std::unique_ptr<dds_qos_t, QosDeleter> qos(dds_create_qos());
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  if (profile == Ros2Qos::kDefault) {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 10);
  } else {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 5);
  }
  return qos;
}

dds_entity_t CreateTopic(bus::Participant& participant, const dds_topic_descriptor_t* type, const std::string& topic) {
  const dds_entity_t t = dds_create_topic(participant.dds_participant(), type, topic.c_str(), nullptr, nullptr);
  if (t < 0) throw Error("ros2: cannot create topic '" + topic + "' of " + type->m_typename + ": " + dds_strretcode(t));
  return t;
}

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::string Ros2DdsTopic(const std::string& ros_topic) {
  if (ros_topic.empty() || ros_topic == "/") throw Error("ros2: empty topic name");
  return "rt" + (ros_topic.front() == '/' ? ros_topic : "/" + ros_topic);
}

Ros2Writer::Ros2Writer(bus::Participant& participant, const dds_topic_descriptor_t* type, const std::string& ros_topic,
                       Ros2Qos qos)
    : participant_(participant), topic_(Ros2DdsTopic(ros_topic)) {
  publisher_ = dds_create_publisher(participant.dds_participant(), nullptr, nullptr);  // The default partition.
  if (publisher_ < 0) throw Error("ros2: cannot create a publisher for '" + topic_ + "': " + dds_strretcode(publisher_));
  try {
    topic_entity_ = CreateTopic(participant, type, topic_);
  } catch (const Error&) {
    dds_delete(publisher_);
    throw;
  }
  writer_ = dds_create_writer(publisher_, topic_entity_, MakeQos(qos).get(), nullptr);
  if (writer_ < 0) {
    dds_delete(topic_entity_);
    dds_delete(publisher_);  // And the children Cyclone made under it.
    throw Error("ros2: cannot create a writer on '" + topic_ + "': " + dds_strretcode(writer_));
  }
  participant_.stats().RecordEndpoint(topic_, "writer", +1);
}

Ros2Writer::~Ros2Writer() {
  participant_.stats().RecordEndpoint(topic_, "writer", -1);
  dds_delete(writer_);
  dds_delete(topic_entity_);
  dds_delete(publisher_);
}

bool Ros2Writer::Write(const void* sample, int64_t source_time_ns) {
  const dds_return_t rc = dds_write_ts(writer_, sample, source_time_ns > 0 ? source_time_ns : NowNs());
  if (rc == DDS_RETCODE_OK) {
    participant_.stats().RecordSent(topic_);
    return true;
  }
  participant_.stats().RecordPublishTimeout(topic_);
  return false;
}

int Ros2Writer::matched_readers() const {
  dds_publication_matched_status_t status{};
  return dds_get_publication_matched_status(writer_, &status) == DDS_RETCODE_OK ? static_cast<int>(status.current_count)
                                                                               : 0;
}

Ros2Reader::Ros2Reader(bus::Participant& participant, const dds_topic_descriptor_t* type, const std::string& ros_topic,
                       Ros2Qos qos)
    : participant_(participant), topic_(Ros2DdsTopic(ros_topic)) {
  subscriber_ = dds_create_subscriber(participant.dds_participant(), nullptr, nullptr);
  if (subscriber_ < 0) throw Error("ros2: cannot create a subscriber for '" + topic_ + "': " + dds_strretcode(subscriber_));
  try {
    topic_entity_ = CreateTopic(participant, type, topic_);
  } catch (const Error&) {
    dds_delete(subscriber_);
    throw;
  }
  reader_ = dds_create_reader(subscriber_, topic_entity_, MakeQos(qos).get(), nullptr);
  if (reader_ >= 0) condition_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
  if (reader_ >= 0 && condition_ >= 0) waitset_ = dds_create_waitset(participant.dds_participant());
  if (reader_ < 0 || condition_ < 0 || waitset_ < 0 ||
      dds_waitset_attach(waitset_, condition_, condition_) != DDS_RETCODE_OK) {
    if (waitset_ > 0) dds_delete(waitset_);
    dds_delete(topic_entity_);
    dds_delete(subscriber_);  // The reader and its condition with it.
    throw Error("ros2: cannot create a reader on '" + topic_ + "': " + dds_strretcode(reader_ < 0 ? reader_ : condition_));
  }
  participant_.stats().RecordEndpoint(topic_, "reader", +1);
}

Ros2Reader::~Ros2Reader() {
  participant_.stats().RecordEndpoint(topic_, "reader", -1);
  dds_delete(waitset_);
  dds_delete(condition_);
  dds_delete(reader_);
  dds_delete(topic_entity_);
  dds_delete(subscriber_);
}

int Ros2Reader::Take(const Handler& handler, std::chrono::milliseconds timeout) {
  if (timeout.count() > 0) {
    dds_attach_t triggered = 0;
    if (dds_waitset_wait(waitset_, &triggered, 1, DDS_MSECS(timeout.count())) <= 0) return 0;
  }
  constexpr int kBatch = 16;
  int handled = 0;
  std::vector<void*> samples(kBatch, nullptr);
  std::vector<dds_sample_info_t> infos(kBatch);
  while (true) {
    std::fill(samples.begin(), samples.end(), nullptr);  // Null buffers: Cyclone loans them.
    const dds_return_t n = dds_take(reader_, samples.data(), infos.data(), kBatch, kBatch);
    if (n < 0) throw Error("ros2: take on '" + topic_ + "' failed: " + dds_strretcode(n));
    if (n == 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[static_cast<size_t>(i)].valid_data) continue;
      participant_.stats().RecordReceived(topic_);
      handler(samples[static_cast<size_t>(i)], infos[static_cast<size_t>(i)].source_timestamp);
      ++handled;
    }
    dds_return_loan(reader_, samples.data(), n);
    if (n < kBatch) break;
  }
  return handled;
}

int Ros2Reader::matched_writers() const {
  dds_subscription_matched_status_t status{};
  return dds_get_subscription_matched_status(reader_, &status) == DDS_RETCODE_OK ? static_cast<int>(status.current_count)
                                                                                : 0;
}

Ros2WaitSet::Ros2WaitSet(bus::Participant& participant)
    : waitset_(dds_create_waitset(participant.dds_participant())) {
  if (waitset_ < 0) throw Error(std::string("ros2: cannot create a waitset: ") + dds_strretcode(waitset_));
}

Ros2WaitSet::~Ros2WaitSet() {
  for (dds_entity_t c : conditions_) dds_delete(c);
  dds_delete(waitset_);
}

void Ros2WaitSet::Add(const Ros2Reader& reader) {
  const dds_entity_t c = dds_create_readcondition(reader.reader_, DDS_ANY_STATE);
  if (c < 0 || dds_waitset_attach(waitset_, c, c) != DDS_RETCODE_OK) {
    if (c > 0) dds_delete(c);
    throw Error("ros2: cannot wait on '" + reader.topic() + "'");
  }
  conditions_.push_back(c);
}

bool Ros2WaitSet::WaitUntil(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now());
  if (left.count() <= 0) return false;
  std::vector<dds_attach_t> triggered(conditions_.size() + 1);
  return dds_waitset_wait(waitset_, triggered.data(), triggered.size(), left.count()) > 0;
}

}  // namespace pse::robot
