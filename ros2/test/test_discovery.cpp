// The node's topics as a ROS 2 graph sees them (docs/ROS2.md): a child process creates every
// endpoint of nbv_ros2 on the domain ROS_DOMAIN_ID names; this process reads Cyclone's built-in
// discovery topics (DCPSPublication, DCPSSubscription) over loopback UDP and checks each topic
// name, type name and QoS against ROS 2's rules: rt/ + the ROS name, pkg::msg::dds_::T_ from
// rosidl's introspection of the ROS type, and rmw's profiles. Nothing is compared with the
// constants the node was built from.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <rosidl_typesupport_introspection_c/message_introspection.h>

#include "nbv/ros2/graph.hpp"
#include "octomap_msgs/msg/dds_/Octomap_.h"

namespace {

using nbv::ros2::Direction;
using nbv::ros2::QosProfile;

constexpr std::uint32_t kDomain = 229;  // private to this test
// Loopback only, unicast discovery: the test neither reaches nor hears the network.
const char* const kLoopback =
    "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>";

std::string rosDdsTypeName(const nbv::ros2::TopicSpec& spec) {
  const auto* m = static_cast<const rosidl_typesupport_introspection_c__MessageMembers*>(spec.ros_type()->data);
  std::string ns = m->message_namespace_;
  for (std::size_t at; (at = ns.find("__")) != std::string::npos;) ns.replace(at, 2, "::");
  return ns + "::dds_::" + m->message_name_ + "_";
}

struct Expected {
  dds_reliability_kind_t reliability;
  dds_durability_kind_t durability;
  std::int32_t depth;
};
// rmw/qos_profiles.h (sensor data, default) and tf2_ros/qos.hpp (tf, tf_static), as published.
Expected expected(QosProfile p) {
  switch (p) {
    case QosProfile::SensorData: return {DDS_RELIABILITY_BEST_EFFORT, DDS_DURABILITY_VOLATILE, 5};
    case QosProfile::Reliable: return {DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, 10};
    case QosProfile::Tf: return {DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, 100};
    case QosProfile::TransientLocal: return {DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_TRANSIENT_LOCAL, 1};
  }
  return {};
}

struct Seen {
  std::string type_name;
  dds_reliability_kind_t reliability;
  dds_durability_kind_t durability;
  dds_history_kind_t history;
  std::int32_t depth;
};

// Every endpoint of other participants a built-in discovery topic has announced, by topic name
// (the observer's own built-in readers are listed too, and left out).
void collect(dds_entity_t reader, const dds_guid_t& self, std::map<std::string, Seen>& seen) {
  void* samples[64] = {nullptr};
  dds_sample_info_t infos[64];
  const int n = dds_take(reader, samples, infos, 64, 64);
  for (int i = 0; i < n; ++i) {
    const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    if (!infos[i].valid_data || std::memcmp(&e->participant_key, &self, sizeof self) == 0) continue;
    Seen s{};
    s.type_name = e->type_name;
    dds_duration_t block;
    dds_qget_reliability(e->qos, &s.reliability, &block);
    dds_qget_durability(e->qos, &s.durability);
    dds_qget_history(e->qos, &s.history, &s.depth);
    seen[e->topic_name] = s;
  }
  if (n > 0) dds_return_loan(reader, samples, n);
}

TEST(Ros2Discovery, EveryTopicOfTheNodeHasRos2sNameTypeAndQosOnTheWire) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The node's side: the participant honours ROS_DOMAIN_ID.
    setenv("ROS_DOMAIN_ID", std::to_string(kDomain).c_str(), 1);
    nbv::ros2::Participant node(nbv::ros2::domainFromEnvironment(), kLoopback);
    for (const auto& spec : nbv::ros2::explorerTopics()) node.endpoint(spec);
    std::this_thread::sleep_for(std::chrono::seconds(30));
    _exit(0);
  }
  std::map<std::string, Seen> publications, subscriptions;
  {
    nbv::ros2::Participant observer(kDomain, kLoopback);
    const dds_entity_t pubs = dds_create_reader(observer.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    const dds_entity_t subs = dds_create_reader(observer.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
    ASSERT_GT(pubs, 0);
    ASSERT_GT(subs, 0);
    dds_guid_t self;
    ASSERT_EQ(dds_get_guid(observer.handle(), &self), DDS_RETCODE_OK);
    const std::size_t want = nbv::ros2::explorerTopics().size();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (publications.size() + subscriptions.size() < want && std::chrono::steady_clock::now() < deadline) {
      collect(pubs, self, publications);
      collect(subs, self, subscriptions);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);

  for (const auto& spec : nbv::ros2::explorerTopics()) {
    SCOPED_TRACE(spec.ros_name);
    auto& table = spec.direction == Direction::Publish ? publications : subscriptions;
    const auto it = table.find("rt" + spec.ros_name);  // ROS 2 design: topic /a/b is DDS rt/a/b
    ASSERT_NE(it, table.end()) << "not discovered";
    const Seen& s = it->second;
    EXPECT_EQ(s.type_name, rosDdsTypeName(spec));
    const Expected e = expected(spec.qos);
    EXPECT_EQ(s.reliability, e.reliability);
    EXPECT_EQ(s.durability, e.durability);
    EXPECT_EQ(s.history, DDS_HISTORY_KEEP_LAST);
    EXPECT_EQ(s.depth, e.depth);
    std::cout << "[ discover ] " << (spec.direction == Direction::Publish ? "pub " : "sub ") << it->first << "  "
              << s.type_name << "  " << (s.reliability == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort")
              << (s.durability == DDS_DURABILITY_TRANSIENT_LOCAL ? " transient_local" : " volatile") << " keep_last "
              << s.depth << "\n";
  }
  // Exactly the node's topics, none other than these, were announced by it.
  EXPECT_EQ(publications.size() + subscriptions.size(), nbv::ros2::explorerTopics().size());
}

const nbv::ros2::TopicSpec& topic(const std::string& ros_name) {
  for (const auto& spec : nbv::ros2::explorerTopics())
    if (spec.ros_name == ros_name) return spec;
  throw std::runtime_error("no topic " + ros_name);
}

// The map is transient local: a subscriber that joins after the map was published (rviz started
// late, `ros2 topic echo --qos-durability transient_local`) still gets it, over the wire, intact.
TEST(Ros2Discovery, ASubscriberJoiningAfterTheMapWasPublishedGetsIt) {
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    nbv::ros2::Participant node(kDomain + 1, kLoopback);
    const dds_entity_t writer = node.endpoint(topic("/nbv_explorer/octomap"));
    std::vector<std::uint8_t> bytes(100);
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 7);
    octomap_msgs_msg_dds__Octomap_ map{};
    map.header_.stamp_.sec_ = 28;
    map.header_.frame_id_ = const_cast<char*>("world");
    map.binary_ = true;
    map.id_ = const_cast<char*>("OcTree");
    map.resolution_ = 0.05;
    map.data_._length = map.data_._maximum = static_cast<std::uint32_t>(bytes.size());
    map.data_._buffer = bytes.data();
    const char done = dds_write(writer, &map) == DDS_RETCODE_OK ? 'y' : 'n';
    (void)!write(ready[1], &done, 1);
    std::this_thread::sleep_for(std::chrono::seconds(30));
    _exit(0);
  }
  char done = 0;
  ASSERT_EQ(read(ready[0], &done, 1), 1);
  ASSERT_EQ(done, 'y');
  nbv::ros2::Participant viewer(kDomain + 1, kLoopback);
  nbv::ros2::TopicSpec late = topic("/nbv_explorer/octomap");
  late.direction = Direction::Subscribe;
  const dds_entity_t transient = viewer.endpoint(late);
  void* samples[1] = {nullptr};
  dds_sample_info_t info;
  int n = 0;
  for (int i = 0; i < 200 && n <= 0; ++i) {
    n = dds_take(transient, samples, &info, 1, 1);
    if (n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(n, 1) << "the transient-local subscriber got no map";
  const auto* got = static_cast<const octomap_msgs_msg_dds__Octomap_*>(samples[0]);
  EXPECT_EQ(got->header_.stamp_.sec_, 28);
  EXPECT_STREQ(got->header_.frame_id_, "world");
  EXPECT_TRUE(got->binary_);
  EXPECT_STREQ(got->id_, "OcTree");
  EXPECT_EQ(got->resolution_, 0.05);
  ASSERT_EQ(got->data_._length, 100u);
  for (std::uint32_t i = 0; i < 100; ++i) EXPECT_EQ(got->data_._buffer[i], static_cast<std::uint8_t>(i * 7));
  dds_return_loan(transient, samples, n);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
}

TEST(Ros2Graph, RosTopicNamesMapToRtAndBadNamesAreRefusedByName) {
  EXPECT_EQ(nbv::ros2::ddsTopicName("/tf"), "rt/tf");
  EXPECT_EQ(nbv::ros2::ddsTopicName("/nbv_explorer/octomap"), "rt/nbv_explorer/octomap");
  for (const char* bad : {"tf", "~/octomap", "/a//b", "/a/", "/a-b", ""}) {
    try {
      nbv::ros2::ddsTopicName(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
}

// rmw_cyclonedds' service topics (rmw_node.cpp): "rq" + name + "Request", "rr" + name + "Reply".
TEST(Ros2Graph, RosServiceNamesMapToRqRequestAndRrReply) {
  const nbv::ros2::ServiceTopics t = nbv::ros2::ddsServiceTopics("/nbv_explorer/save_map");
  EXPECT_EQ(t.request, "rq/nbv_explorer/save_mapRequest");
  EXPECT_EQ(t.reply, "rr/nbv_explorer/save_mapReply");
  EXPECT_THROW(nbv::ros2::ddsServiceTopics("save_map"), std::invalid_argument);
}

TEST(Ros2Graph, RosDomainIdIsReadAsRclDoesAndBadValuesNameTheVariable) {
  unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(nbv::ros2::domainFromEnvironment(), 0u);
  setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(nbv::ros2::domainFromEnvironment(), 42u);
  for (const char* bad : {"-1", "233", "4x", " 7"}) {
    setenv("ROS_DOMAIN_ID", bad, 1);
    try {
      nbv::ros2::domainFromEnvironment();
      ADD_FAILURE() << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("ROS_DOMAIN_ID"), std::string::npos);
    }
  }
  unsetenv("ROS_DOMAIN_ID");
}

}  // namespace
