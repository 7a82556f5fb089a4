#include "nbv/ros2/graph.hpp"

#include "rmw_dds_common/msg/dds_/ParticipantEntitiesInfo_.h"

#include <cstdlib>
#include <algorithm>
#include <cctype>
#include <cstring>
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
  return endpoint(ddsTopicName(names_.resolve(spec.ros_name)), spec.type, spec.qos, spec.direction);
}

void Participant::setNames(NodeNames names) {
  names.validate();
  names_ = std::move(names);
}

namespace {

const std::string kDeclaredPrivate = "/nbv_explorer/";

bool validToken(const std::string& t) {
  return !t.empty() && !std::isdigit(static_cast<unsigned char>(t[0])) &&
         t.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
}

// rcl's expansion of a name given on the command line or declared: "~" is the node, "/" absolute,
// anything else in the namespace.
std::string expand(const NodeNames& n, const std::string& name) {
  if (name == "~") return n.fullyQualified();
  if (name.rfind("~/", 0) == 0) return n.fullyQualified() + name.substr(1);
  if (!name.empty() && name[0] == '/') return name;
  return (n.ns == "/" ? "/" : n.ns + "/") + name;
}

}  // namespace

std::string NodeNames::fullyQualified() const { return (ns == "/" ? "/" : ns + "/") + name; }

void NodeNames::validate() const {
  if (!validToken(name))
    throw std::invalid_argument("node name '" + name + "': must be letters, digits and '_', not starting with a digit");
  bool ok = !ns.empty() && ns[0] == '/' && (ns == "/" || ns.back() != '/');
  for (std::size_t at = 1; ok && at < ns.size();) {
    const std::size_t end = std::min(ns.find('/', at), ns.size());
    ok = validToken(ns.substr(at, end - at));
    at = end + 1;
  }
  if (!ok) throw std::invalid_argument("node namespace '" + ns + "': must be '/' or '/' followed by '/'-separated tokens");
}

std::string NodeNames::resolve(const std::string& declared) const {
  std::string as_node_sees;
  if (declared.rfind(kDeclaredPrivate, 0) == 0) as_node_sees = "~/" + declared.substr(kDeclaredPrivate.size());
  else if (declared == "/tf" || declared == "/tf_static") as_node_sees = declared;
  else as_node_sees = declared.substr(declared.empty() || declared[0] != '/' ? 0 : 1);
  const std::string resolved = expand(*this, as_node_sees);
  for (const auto& [from, to] : remaps)
    if (expand(*this, from) == resolved) return expand(*this, to);
  return resolved;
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
  (direction == Direction::Publish ? writers_ : readers_).push_back(e);
  if (discovery_info_ > 0) publishEntities();
  return e;
}

std::array<std::uint8_t, 24> Participant::gid(dds_entity_t entity) {
  // rmw_cyclonedds' convert_guid_to_gid: the GUID's 16 bytes at the front of RMW_GID_STORAGE_SIZE.
  dds_guid_t guid;
  if (dds_get_guid(entity, &guid) < 0) throw std::runtime_error("dds_get_guid failed");
  std::array<std::uint8_t, 24> out{};
  std::memcpy(out.data(), guid.v, sizeof guid.v);
  return out;
}

void Participant::announceNode() {
  if (discovery_info_ > 0) return;
  dds_qos_t* qos = makeQos(QosProfile::TransientLocal);
  const dds_entity_t topic = dds_create_topic(participant_, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
                                              "ros_discovery_info", nullptr, nullptr);
  discovery_info_ = topic > 0 ? dds_create_writer(participant_, topic, qos, nullptr) : topic;
  dds_delete_qos(qos);
  if (discovery_info_ < 0) {
    const dds_return_t rc = discovery_info_;
    discovery_info_ = 0;
    throw std::runtime_error(std::string("DDS topic ros_discovery_info: ") + dds_strretcode(rc));
  }
  publishEntities();
}

void Participant::publishEntities() {
  using Gid = rmw_dds_common_msg_dds__Gid_;
  auto gids = [](const std::vector<dds_entity_t>& entities) {
    std::vector<Gid> out(entities.size());
    for (std::size_t i = 0; i < entities.size(); ++i) {
      const auto g = gid(entities[i]);
      std::memcpy(out[i].data_, g.data(), g.size());
    }
    return out;
  };
  std::vector<Gid> reader_gids = gids(readers_), writer_gids = gids(writers_);
  // string<=256: Cyclone's bounded strings are char[257]; validate() keeps names to ROS's tokens.
  rmw_dds_common_msg_dds__NodeEntitiesInfo_ node{};
  if (names_.ns.size() >= sizeof node.node_namespace_ || names_.name.size() >= sizeof node.node_name_)
    throw std::invalid_argument("node name or namespace longer than 256 characters (rmw_dds_common's bound)");
  std::memcpy(node.node_namespace_, names_.ns.c_str(), names_.ns.size() + 1);
  std::memcpy(node.node_name_, names_.name.c_str(), names_.name.size() + 1);
  node.reader_gid_seq_ = {static_cast<std::uint32_t>(reader_gids.size()), static_cast<std::uint32_t>(reader_gids.size()),
                          reader_gids.data(), false};
  node.writer_gid_seq_ = {static_cast<std::uint32_t>(writer_gids.size()), static_cast<std::uint32_t>(writer_gids.size()),
                          writer_gids.data(), false};
  rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ info{};
  const auto self = gid(participant_);
  std::memcpy(info.gid_.data_, self.data(), self.size());
  info.node_entities_info_seq_ = {1, 1, &node, false};
  const dds_return_t rc = dds_write(discovery_info_, &info);
  if (rc < 0) throw std::runtime_error(std::string("ros_discovery_info: ") + dds_strretcode(rc));
}

}  // namespace nbv::ros2
