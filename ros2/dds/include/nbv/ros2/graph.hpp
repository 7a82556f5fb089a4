// The ROS 2 graph conventions on plain Cyclone DDS (docs/ROS2.md): what makes a DDS participant,
// topic or endpoint look like rclcpp's to a Humble or Jazzy graph running rmw_cyclonedds_cpp.
//  - The participant joins domain ROS_DOMAIN_ID (0 when unset), as rcl does.
//  - ROS topic /a/b is DDS topic rt/a/b (ROS 2 design, "Topic and Service name mapping to DDS").
//  - Message type pkg/msg/T is DDS type pkg::msg::dds_::T_; the generated descriptors carry it.
//  - QoS profiles are rmw's (rmw/qos_profiles.h) and tf2_ros's, mapped as rmw_cyclonedds does.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <dds/dds.h>
#include <rosidl_runtime_c/message_type_support_struct.h>

namespace nbv::ros2 {

// ROS_DOMAIN_ID as rcl reads it: unset or empty = 0; otherwise a whole number in [0, 232]
// (DDS's limit for the RTPS port mapping). Anything else throws std::invalid_argument naming
// the variable and the value.
std::uint32_t domainFromEnvironment();

// The DDS topic name of a fully qualified ROS topic name: "/tf" -> "rt/tf". Relative names, "~",
// empty tokens, a trailing "/" or characters outside [A-Za-z0-9_/] throw std::invalid_argument.
std::string ddsTopicName(const std::string& ros_topic);

// The request and reply topics of a fully qualified ROS service name, as rmw_cyclonedds names them:
// "/a/b" -> {"rq/a/bRequest", "rr/a/bReply"}. Bad names throw as ddsTopicName does.
struct ServiceTopics {
  std::string request, reply;
};
ServiceTopics ddsServiceTopics(const std::string& ros_service);

enum class QosProfile {
  SensorData,     // rmw_qos_profile_sensor_data: best effort, volatile, keep last 5
  Reliable,       // rmw_qos_profile_default and _services_default: reliable, volatile, keep last 10
  Tf,             // tf2_ros DynamicBroadcasterQoS/DynamicListenerQoS: reliable, volatile, last 100
  TransientLocal  // tf2_ros StaticBroadcasterQoS and latched maps: reliable, transient local, last 1
};

// The Cyclone QoS of a profile; the caller owns it (dds_delete_qos).
dds_qos_t* makeQos(QosProfile profile);

enum class Direction { Publish, Subscribe };

// One topic a node speaks: its ROS name, the generated DDS type, rosidl's description of the
// same ROS type (which the tests check the wire against), the profile and the direction.
struct TopicSpec {
  std::string ros_name;
  const dds_topic_descriptor_t* type;
  const rosidl_message_type_support_t* (*ros_type)();
  QosProfile qos;
  Direction direction;
};

// The topics of nbv_ros2 (node name nbv_explorer) with their default names: the inputs (clouds or
// depth images, joint states, tf) and the outputs (the trajectory command, the map, the markers).
const std::vector<TopicSpec>& explorerTopics();

// A participant on the ROS domain. Optional config is Cyclone XML (CYCLONEDDS_URI's form), for
// tests that keep to the loopback interface; empty = Cyclone's defaults and CYCLONEDDS_URI.
class Participant {
 public:
  explicit Participant(std::uint32_t domain, const std::string& config = "");
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const { return participant_; }
  // A new writer (Publish) or reader (Subscribe) on the spec's DDS topic with the profile's QoS;
  // throws std::invalid_argument for a bad ROS name and std::runtime_error naming the topic and
  // type when Cyclone refuses.
  dds_entity_t endpoint(const TopicSpec& spec);
  // The same on a DDS topic named as given (a service's rq/ or rr/ topic).
  dds_entity_t endpoint(const std::string& dds_topic, const dds_topic_descriptor_t* type, QosProfile qos,
                        Direction direction);

 private:
  dds_entity_t domain_ = 0;
  dds_entity_t participant_ = 0;
};

}  // namespace nbv::ros2
