#include "nbv/ros2/graph.hpp"

#include <cstdlib>
#include <stdexcept>

namespace nbv::ros2 {

std::uint32_t domainFromEnvironment() {
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (env == nullptr || *env == '\0') return 0;
  const std::string value = env;
  if (value.find_first_not_of("0123456789") != std::string::npos || value.size() > 3 || std::stoul(value) > 232)
    throw std::invalid_argument("ROS_DOMAIN_ID: expected a whole number from 0 to 232, got '" + value + "'");
  return static_cast<std::uint32_t>(std::stoul(value));
}

std::string ddsTopicName(const std::string& ros_topic) {
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("ROS topic name '" + ros_topic + "': " + why);
  };
  if (ros_topic.size() < 2 || ros_topic[0] != '/') throw bad("must be fully qualified (start with '/')");
  if (ros_topic.back() == '/') throw bad("must not end with '/'");
  if (ros_topic.find("//") != std::string::npos) throw bad("has an empty token");
  if (ros_topic.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_/") !=
      std::string::npos)
    throw bad("may hold only letters, digits, '_' and '/'");
  return "rt" + ros_topic;
}

ServiceTopics ddsServiceTopics(const std::string& ros_service) {
  const std::string name = ddsTopicName(ros_service).substr(2);  // the checks; "rt" dropped
  return {"rq" + name + "Request", "rr" + name + "Reply"};
}

namespace {

struct Profile {
  dds_reliability_kind_t reliability;
  dds_durability_kind_t durability;
  std::int32_t depth;
};

Profile profileOf(QosProfile profile) {
  switch (profile) {
    case QosProfile::SensorData: return {DDS_RELIABILITY_BEST_EFFORT, DDS_DURABILITY_VOLATILE, 5};
    case QosProfile::Reliable: return {DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, 10};
    case QosProfile::Tf: return {DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, 100};
    case QosProfile::TransientLocal: return {DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_TRANSIENT_LOCAL, 1};
  }
  throw std::invalid_argument("unknown QoS profile");
}

}  // namespace

// As rmw_cyclonedds_cpp's create_readwrite_qos (humble): no autodispose, keep last N, reliable
// with an unbounded blocking time, and for transient local a durability service keeping the same
// N, which is what Cyclone serves late joiners from; liveliness automatic with no lease.
dds_qos_t* makeQos(QosProfile profile) {
  const Profile p = profileOf(profile);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_writer_data_lifecycle(qos, false);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, p.depth);
  dds_qset_reliability(qos, p.reliability, p.reliability == DDS_RELIABILITY_RELIABLE ? DDS_INFINITY : 0);
  dds_qset_durability(qos, p.durability);
  if (p.durability == DDS_DURABILITY_TRANSIENT_LOCAL)
    dds_qset_durability_service(qos, DDS_SECS(0), DDS_HISTORY_KEEP_LAST, p.depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  return qos;
}

Participant::Participant(std::uint32_t domain, const std::string& config) {
  if (!config.empty()) {
    domain_ = dds_create_domain(domain, config.c_str());
    if (domain_ < 0) throw std::runtime_error("DDS domain " + std::to_string(domain) + ": " + dds_strretcode(domain_));
  }
  // rmw_cyclonedds marks its participants with the security enclave; "/" is rcl's default.
  dds_qos_t* qos = dds_create_qos();
  const std::string user_data = "enclave=/;";
  dds_qset_userdata(qos, user_data.data(), user_data.size());
  participant_ = dds_create_participant(domain, qos, nullptr);
  dds_delete_qos(qos);
  if (participant_ < 0)
    throw std::runtime_error("DDS participant on domain " + std::to_string(domain) + ": " + dds_strretcode(participant_));
}

Participant::~Participant() {
  dds_delete(participant_);
  if (domain_ > 0) dds_delete(domain_);
}

dds_entity_t Participant::endpoint(const TopicSpec& spec) {
  return endpoint(ddsTopicName(spec.ros_name), spec.type, spec.qos, spec.direction);
}

dds_entity_t Participant::endpoint(const std::string& name, const dds_topic_descriptor_t* type, QosProfile profile,
                                   Direction direction) {
  dds_qos_t* qos = makeQos(profile);
  // The topic gets no QoS of its own, as in rmw_cyclonedds: endpoints of different profiles on one
  // topic (a transient-local and a volatile reader) must not conflict over the topic's QoS.
  const dds_entity_t topic = dds_create_topic(participant_, type, name.c_str(), nullptr, nullptr);
  dds_entity_t e = topic;
  if (topic > 0)
    e = direction == Direction::Publish ? dds_create_writer(participant_, topic, qos, nullptr)
                                        : dds_create_reader(participant_, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (e < 0) throw std::runtime_error("DDS topic " + name + " (" + type->m_typename + "): " + dds_strretcode(e));
  return e;
}

}  // namespace nbv::ros2
