#include "core/bus/raw_endpoint.h"

#include <dds/dds.h>

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include "core/bus/qos_internal.h"
#include "core/error.h"
#include "proto/envelope.h"

namespace pse::bus {
namespace {

dds_entity_t CreateTopic(const Participant& participant, const std::string& name) {
  const dds_entity_t topic =
      dds_create_topic(participant.dds_participant(), &pse_wire_Envelope_desc, name.c_str(),
                       nullptr, nullptr);
  if (topic < 0) {
    throw Error("bus: cannot create topic '" + name + "': " + dds_strretcode(topic));
  }
  return topic;
}

}  // namespace

RawPublisher::RawPublisher(Participant& participant, std::string_view topic, QosProfile profile)
    : participant_(participant), topic_(topic) {
  topic_entity_ = CreateTopic(participant_, topic_);
  QosPtr qos = MakeEndpointQos(profile, participant_.options());
  writer_ = dds_create_writer(participant_.dds_publisher(), topic_entity_, qos.get(), nullptr);
  if (writer_ < 0) {
    throw Error("bus: cannot create a writer on topic '" + topic_ + "': " + dds_strretcode(writer_));
  }
  participant_.stats().RecordEndpoint(topic_, "writer", +1);
}

RawPublisher::~RawPublisher() {
  participant_.stats().RecordEndpoint(topic_, "writer", -1);
  dds_delete(writer_);
  dds_delete(topic_entity_);
}

bool RawPublisher::Write(const EnvelopeView& sample) {
  // The envelope only points at the caller's bytes; dds_write serialises them.
  const std::string run_id(sample.run_id);
  const std::string type_name(sample.type_name);
  pse_wire_Envelope envelope{};
  envelope.run_id = const_cast<char*>(run_id.c_str());
  envelope.type_name = const_cast<char*>(type_name.c_str());
  envelope.payload._buffer = const_cast<uint8_t*>(sample.payload);
  envelope.payload._length = static_cast<uint32_t>(sample.size);
  envelope.payload._maximum = static_cast<uint32_t>(sample.size);
  envelope.payload._release = false;
  const dds_return_t rc = dds_write(writer_, &envelope);
  if (rc == DDS_RETCODE_OK) {
    participant_.stats().RecordSent(topic_);
    return true;
  }
  if (rc == DDS_RETCODE_TIMEOUT) {
    participant_.stats().RecordPublishTimeout(topic_);
    return false;
  }
  throw Error("bus: write on topic '" + topic_ + "' failed: " + dds_strretcode(rc));
}

bool RawPublisher::WaitForSubscribers(int count, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    dds_publication_matched_status_t status{};
    if (dds_get_publication_matched_status(writer_, &status) == DDS_RETCODE_OK &&
        static_cast<int>(status.current_count) >= count) {
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

RawSubscriber::RawSubscriber(Participant& participant, std::string_view topic, QosProfile profile,
                             std::string_view type_name)
    : participant_(participant), topic_(topic), type_name_(type_name) {
  topic_entity_ = CreateTopic(participant_, topic_);
  QosPtr qos = MakeEndpointQos(profile, participant_.options());
  reader_ = dds_create_reader(participant_.dds_subscriber(), topic_entity_, qos.get(), nullptr);
  if (reader_ < 0) {
    throw Error("bus: cannot create a reader on topic '" + topic_ + "': " + dds_strretcode(reader_));
  }
  read_condition_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
  waitset_ = dds_create_waitset(participant_.dds_participant());
  if (read_condition_ < 0 || waitset_ < 0 ||
      dds_waitset_attach(waitset_, read_condition_, read_condition_) != DDS_RETCODE_OK) {
    throw Error("bus: cannot set up waiting on topic '" + topic_ + "'");
  }
  participant_.stats().RecordEndpoint(topic_, "reader", +1);
}

RawSubscriber::~RawSubscriber() {
  participant_.stats().RecordEndpoint(topic_, "reader", -1);
  dds_delete(waitset_);
  dds_delete(read_condition_);
  dds_delete(reader_);
  dds_delete(topic_entity_);
}

bool RawSubscriber::Wait(std::chrono::milliseconds timeout) {
  if (timeout.count() <= 0) return true;
  dds_attach_t triggered = 0;
  return dds_waitset_wait(waitset_, &triggered, 1, DDS_MSECS(timeout.count())) > 0;
}

size_t RawSubscriber::Take(std::chrono::milliseconds timeout, size_t max_samples,
                           const PayloadHandler& handler) {
  constexpr size_t kBatch = 64;
  if (!Wait(timeout)) return 0;
  size_t handled = 0;
  size_t remaining = max_samples;
  std::vector<void*> samples(kBatch, nullptr);
  std::vector<dds_sample_info_t> infos(kBatch);
  while (remaining > 0) {
    const size_t want = std::min(kBatch, remaining);
    std::fill(samples.begin(), samples.end(), nullptr);  // Null buffers: Cyclone loans them.
    const dds_return_t n = dds_take(reader_, samples.data(), infos.data(), want,
                                    static_cast<uint32_t>(want));
    if (n < 0) throw Error("bus: take on topic '" + topic_ + "' failed: " + dds_strretcode(n));
    if (n == 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;  // Dispose / unregister notifications carry no data.
      const auto* envelope = static_cast<const pse_wire_Envelope*>(samples[i]);
      const char* run = envelope->run_id ? envelope->run_id : "";
      const char* type = envelope->type_name ? envelope->type_name : "";
      if (participant_.options().run_id != run) {
        participant_.stats().RecordDrop(topic_, drop_reason::kForeignRun,
                                        std::string("sample of run '") + run + "'");
      } else if (type_name_ != type) {
        participant_.stats().RecordDrop(topic_, drop_reason::kWrongType,
                                        std::string("expected ") + type_name_ + ", got '" + type + "'");
      } else if (!handler(envelope->payload._buffer, envelope->payload._length)) {
        participant_.stats().RecordDrop(
            topic_, drop_reason::kParseError,
            "payload of " + std::to_string(envelope->payload._length) + " bytes is not a valid " +
                type_name_);
      } else {
        ++handled;
      }
    }
    dds_return_loan(reader_, samples.data(), n);
    remaining -= static_cast<size_t>(n);
    if (static_cast<size_t>(n) < want) break;
  }
  if (handled > 0) participant_.stats().RecordReceived(topic_, handled);
  return handled;
}

int RawSubscriber::publisher_count() const {
  dds_subscription_matched_status_t status{};
  if (dds_get_subscription_matched_status(reader_, &status) != DDS_RETCODE_OK) return 0;
  return static_cast<int>(status.current_count);
}

}  // namespace pse::bus
