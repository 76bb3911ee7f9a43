// Writers and readers of ROS 2 topics on a pse participant: the DDS types
// idlc compiled from proto/ros2/, the topic names and the QoS ROS 2 uses, in
// the default partition where ROS 2 nodes are (pse's own topics live in the
// run's partition). A ROS 2 node on rmw_cyclonedds_cpp in the same DDS domain
// hears these endpoints directly.
//
//   Ros2Writer cmd(participant, &geometry_msgs_msg_dds__Twist__desc, "/robot_0/cmd_vel", Ros2Qos::kDefault);
//   cmd.Write(&twist);
//
// Construction throws pse::Error naming the topic. One thread per endpoint.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/bus/participant.h"

namespace pse::robot {

// ROS 2's topic name on DDS: "/ns/name" → "rt/ns/name" (a name without the
// leading slash is taken as absolute). Throws pse::Error for an empty name.
std::string Ros2DdsTopic(const std::string& ros_topic);

enum class Ros2Qos {
  kDefault,     // ROS 2's default profile: reliable, volatile, keep last 10 (commands).
  kSensorData,  // ROS 2's sensor-data profile: best effort, volatile, keep last 5 (poses).
};

class Ros2Writer {
 public:
  Ros2Writer(bus::Participant& participant, const dds_topic_descriptor_t* type, const std::string& ros_topic, Ros2Qos qos);
  ~Ros2Writer();
  Ros2Writer(const Ros2Writer&) = delete;
  Ros2Writer& operator=(const Ros2Writer&) = delete;

  // Writes one sample of the writer's type. `source_time_ns` (since the Unix
  // epoch; 0: now) is the DDS source timestamp readers see. Returns false if
  // the write failed (counted by the participant's bus stats).
  bool Write(const void* sample, int64_t source_time_ns = 0);
  int matched_readers() const;
  const std::string& topic() const { return topic_; }

 private:
  bus::Participant& participant_;
  std::string topic_;
  dds_entity_t publisher_ = 0, topic_entity_ = 0, writer_ = 0;
};

class Ros2Reader {
 public:
  Ros2Reader(bus::Participant& participant, const dds_topic_descriptor_t* type, const std::string& ros_topic, Ros2Qos qos);
  ~Ros2Reader();
  Ros2Reader(const Ros2Reader&) = delete;
  Ros2Reader& operator=(const Ros2Reader&) = delete;

  // Calls `handler(sample, source_time_ns)` for every sample that arrived,
  // oldest first; waits up to `timeout` for the first. Returns the count.
  using Handler = std::function<void(const void* sample, int64_t source_time_ns)>;
  int Take(const Handler& handler, std::chrono::milliseconds timeout = std::chrono::milliseconds(0));
  int matched_writers() const;
  const std::string& topic() const { return topic_; }

 private:
  friend class Ros2WaitSet;
  bus::Participant& participant_;
  std::string topic_;
  dds_entity_t subscriber_ = 0, topic_entity_ = 0, reader_ = 0, condition_ = 0, waitset_ = 0;
};

// Waits for data on any of several readers, so that a loop takes each sample
// as it arrives (and can time its arrival) instead of at its next tick.
class Ros2WaitSet {
 public:
  explicit Ros2WaitSet(bus::Participant& participant);
  ~Ros2WaitSet();
  Ros2WaitSet(const Ros2WaitSet&) = delete;
  Ros2WaitSet& operator=(const Ros2WaitSet&) = delete;

  // The reader must outlive this waitset.
  void Add(const Ros2Reader& reader);
  // True when a reader has data, false at `deadline`.
  bool WaitUntil(std::chrono::steady_clock::time_point deadline);

 private:
  dds_entity_t waitset_ = 0;
  std::vector<dds_entity_t> conditions_;
};

}  // namespace pse::robot
