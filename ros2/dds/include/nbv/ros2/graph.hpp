// The ROS 2 graph conventions on plain Cyclone DDS (docs/ROS2.md): what makes a DDS participant,
// topic or endpoint look like rclcpp's to a Humble or Jazzy graph running rmw_cyclonedds_cpp.
//  - The participant joins domain ROS_DOMAIN_ID (0 when unset), as rcl does.
//  - ROS topic /a/b is DDS topic rt/a/b (ROS 2 design, "Topic and Service name mapping to DDS").
//  - Message type pkg/msg/T is DDS type pkg::msg::dds_::T_; the generated descriptors carry it.
//  - QoS profiles are rmw's (rmw/qos_profiles.h) and tf2_ros's, mapped as rmw_cyclonedds does.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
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

// A node's name, namespace and remapping rules (ROS 2's `--ros-args -r from:=to`, `-r __node:=`,
// `-r __ns:=`), and how they turn the names the node declares into the names on the wire. The
// declared names are explorerTopics()' and the services': "/nbv_explorer/x" is private (rclcpp's
// "~/x": under the node's namespace and name), "/tf" and "/tf_static" are absolute (tf2_ros's own
// names), every other is relative ("/cloud" is "cloud": in the node's namespace), as the ROS 1
// node's private, tf and relative names. The defaults (nbv_explorer in "/", no rule) resolve every
// declared name to itself.
struct NodeNames {
  std::string name = "nbv_explorer", ns = "/";
  std::vector<std::pair<std::string, std::string>> remaps;  // from, to; the first that matches wins
  // The fully qualified name on the wire of a declared name.
  std::string resolve(const std::string& declared) const;
  // "/ns/name".
  std::string fullyQualified() const;
  // std::invalid_argument naming the node name or namespace when either is not a valid ROS name.
  void validate() const;
};

// A participant on the ROS domain. Optional config is Cyclone XML (CYCLONEDDS_URI's form), for
// tests that keep to the loopback interface; empty = Cyclone's defaults and CYCLONEDDS_URI.
class Participant {
 public:
  explicit Participant(std::uint32_t domain, const std::string& config = "");
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const { return participant_; }
  // The node this participant speaks for; its names resolve every endpoint's ROS name.
  void setNames(NodeNames names);
  const NodeNames& names() const { return names_; }
  // Announces the node on ros_discovery_info as rmw_cyclonedds does (rmw_dds_common's graph: what
  // `ros2 node list` and `ros2 topic info -v` read): one rmw_dds_common/msg/ParticipantEntitiesInfo
  // with the participant's gid and one node (names()) holding the gids of every reader and writer
  // made so far, republished whenever another is made. Reliable, transient local, keep last 1, on
  // the DDS topic "ros_discovery_info" (no rt/ prefix: avoid_ros_namespace_conventions).
  void announceNode();
  // The 24 bytes of an entity's rmw gid as rmw_cyclonedds makes it: the 16-byte DDS GUID, zeros after.
  static std::array<std::uint8_t, 24> gid(dds_entity_t entity);
  // A new writer (Publish) or reader (Subscribe) on the spec's DDS topic with the profile's QoS;
  // throws std::invalid_argument for a bad ROS name and std::runtime_error naming the topic and
  // type when Cyclone refuses.
  dds_entity_t endpoint(const TopicSpec& spec);
  // The same on a DDS topic named as given (a service's rq/ or rr/ topic).
  dds_entity_t endpoint(const std::string& dds_topic, const dds_topic_descriptor_t* type, QosProfile qos,
                        Direction direction);

 private:
  dds_entity_t domain_ = 0;
  void publishEntities();
  dds_entity_t participant_ = 0;
  NodeNames names_;
  std::vector<dds_entity_t> readers_, writers_;
  dds_entity_t discovery_info_ = 0;  // after announceNode()
};

}  // namespace nbv::ros2
