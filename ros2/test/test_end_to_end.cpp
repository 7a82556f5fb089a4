// The whole loop over DDS (docs/ROS2.md): nbv_ros2_sim (the built-in simulator with its judge)
// and nbv_ros2 as two processes on a private ROS domain, loopback UDP only, started and stopped by
// the test. The node explores tests/data/scene_small.yaml with the CLI's config and seed and must
// end within 2 points of the CLI's run of the same scene, with no collision; the names and types
// on the wire are read from Cyclone's discovery (DCPSPublication, DCPSSubscription) and held
// against ROS 2's mapping rules, not against the node's own table; the map served transient-local
// is OctoMap's binary of the run's final map. Then the failures named as the ROS 1 node names
// them: no camera transform, clouds with no finite point. Then the inputs and names of ROS 2's
// side: depth images, parameter files, remapping and ros_discovery_info. Every wait is bounded and
// named.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>

#include "nbv/ros2/action.hpp"
#include "nbv/ros2/endpoints.hpp"
#include "nbv/ros2/graph.hpp"
#include "nbv_explorer/action/Explore_rpc.h"
#include "nbv_explorer/srv/Capture_rpc.h"
#include "nbv_explorer/srv/NextBestView_rpc.h"
#include "nbv_explorer/srv/SaveMap_rpc.h"
#include "octomap_msgs/msg/dds_/Octomap_.h"
#include "sensor_msgs/msg/dds_/JointState_.h"
#include "std_srvs/srv/Trigger_rpc.h"
#include "rmw_dds_common/msg/dds_/ParticipantEntitiesInfo_.h"

namespace {

const std::string kData = NBV_SOURCE_DIR;
const std::string kScene = kData + "/tests/data/scene_small.yaml";
const std::string kConfig = kData + "/tests/data/config_fast.yaml";
// Loopback only, unicast discovery; clouds of 640 x 480 points are ~3 MB of best-effort
// fragments, so the receive buffer is raised to what the kernel allows here (net.core.rmem_max).
const std::string kLoopback =
    "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "<Internal><SocketReceiveBufferSize min=\"default\" max=\"4MiB\"/></Internal>";

using Clock = std::chrono::steady_clock;

bool waitUntil(double timeout_s, const std::function<bool()>& done) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return done();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh directory for one test's files, removed when the test passed (kept for a failure).
std::string tmpDir(const std::string& name) {
  std::string t = "/tmp/nbv_ros2_e2e_" + name + "_XXXXXX";
  if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp");
  // gtest owns the listener; it acts once, at the end of the test that made the directory.
  struct Cleanup : testing::EmptyTestEventListener {
    std::string dir, test;
    void OnTestEnd(const testing::TestInfo& info) override {
      if (dir.empty() || info.name() != test) return;
      if (info.result()->Passed()) std::filesystem::remove_all(dir);
      dir.clear();
    }
  };
  auto* cleanup = new Cleanup;
  cleanup->dir = t;
  cleanup->test = testing::UnitTest::GetInstance()->current_test_info()->name();
  testing::UnitTest::GetInstance()->listeners().Append(cleanup);
  return t;
}

// A child process with its own log, on the test's domain; stopped (SIGTERM, then SIGKILL) by id.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log, std::uint32_t domain) : log_(log) {
    pid_ = fork();
    if (pid_ == 0) {
      setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
      setenv("CYCLONEDDS_URI", ("<CycloneDDS><Domain id=\"any\">" + kLoopback + "</Domain></CycloneDDS>").c_str(), 1);
      setenv("NBV_DATA_DIR", kData.c_str(), 1);
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
  }
  ~Process() { stop(); }
  // The exit code after SIGTERM (-1: it had to be killed).
  int stop(double timeout_s = 10) {
    if (pid_ <= 0) return code_;
    kill(pid_, SIGTERM);
    if (!waitUntil(timeout_s, [&] { return reaped(); })) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      code_ = -1;
    }
    pid_ = 0;
    return code_;
  }
  bool running() { return pid_ > 0 && !reaped(); }
  std::string tail() const {
    const std::string s = slurp(log_);
    return s.size() > 3000 ? s.substr(s.size() - 3000) : s;
  }

 private:
  bool reaped() {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) != pid_) return false;
    code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    pid_ = 0;
    return true;
  }
  pid_t pid_ = 0;
  int code_ = -1;
  std::string log_;
};

// Every endpoint of other participants the observer's discovery has seen:
// (publication?, DDS topic, DDS type, participant key).
using Endpoint = std::tuple<bool, std::string, std::string, std::string>;

std::string key(const dds_guid_t& g) { return std::string(reinterpret_cast<const char*>(g.v), 12); }

class Observer {
 public:
  explicit Observer(std::uint32_t domain) : participant_(domain, kLoopback) {
    pubs_ = dds_create_reader(participant_.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    subs_ = dds_create_reader(participant_.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
    dds_guid_t self;
    dds_get_guid(participant_.handle(), &self);
    self_ = key(self);
  }
  const std::set<Endpoint>& poll() {
    collect(pubs_, true);
    collect(subs_, false);
    return seen_;
  }
  std::set<Endpoint> of(const std::string& participant) {
    std::set<Endpoint> out;
    for (const Endpoint& e : poll())
      if (std::get<3>(e) == participant) out.insert(e);
    return out;
  }
  // The 16-byte GUIDs of a participant's writers (publication) or readers, with their DDS topics.
  std::set<std::pair<std::string, std::string>> guids(const std::string& participant, bool publication) {
    poll();
    std::set<std::pair<std::string, std::string>> out;
    for (const auto& [pub, topic, p, guid] : guids_)
      if (pub == publication && p == participant) out.insert({topic, guid});
    return out;
  }
  nbv::ros2::Participant& participant() { return participant_; }

 private:
  void collect(dds_entity_t reader, bool publication) {
    void* samples[64] = {nullptr};
    dds_sample_info_t infos[64];
    const int n = dds_take(reader, samples, infos, 64, 64);
    for (int i = 0; i < n; ++i) {
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!infos[i].valid_data) continue;
      const std::string p(reinterpret_cast<const char*>(e->participant_key.v), 12);
      if (p != self_) {
        seen_.insert({publication, e->topic_name, e->type_name, p});
        guids_.insert({publication, e->topic_name, p, std::string(reinterpret_cast<const char*>(e->key.v), 16)});
      }
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  nbv::ros2::Participant participant_;
  dds_entity_t pubs_, subs_;
  std::string self_;
  std::set<Endpoint> seen_;
  std::set<std::tuple<bool, std::string, std::string, std::string>> guids_;
};

// ROS 2's mapping (design article "Topic and Service name mapping to DDS"; rosidl_generator_dds_idl):
// topic /a/b is rt/a/b; type pkg/msg/T is pkg::msg::dds_::T_.
Endpoint ros2Endpoint(bool publication, const std::string& ros_topic, const std::string& ros_type,
                      const std::string& participant) {
  std::string type = ros_type;
  for (std::size_t at; (at = type.find('/')) != std::string::npos;) type.replace(at, 1, "::");
  const std::size_t last = type.rfind("::");
  type = type.substr(0, last) + "::dds_::" + type.substr(last + 2) + "_";
  return {publication, "rt" + ros_topic, type, participant};
}

// An action's endpoints as rcl_action and rmw_cyclonedds name them: action /a has services
// /a/_action/{send_goal,get_result,cancel_goal} (rq/...Request, rr/...Reply) and topics
// /a/_action/{feedback,status}; an action's service types are pkg::action::dds_::<Name>_SendGoal_
// Request_ and so on (`type` = "pkg::action::dds_::<Name>_"), its cancel service is action_msgs'
// CancelGoal. The server reads requests and writes replies, feedback and status; a client the
// other way round.
std::set<Endpoint> actionEndpoints(const std::string& ros_action, const std::string& type, bool server,
                                   const std::string& participant) {
  const std::string a = ros_action.substr(1) + "/_action/";
  return {{!server, "rq/" + a + "send_goalRequest", type + "SendGoal_Request_", participant},
          {server, "rr/" + a + "send_goalReply", type + "SendGoal_Response_", participant},
          {!server, "rq/" + a + "get_resultRequest", type + "GetResult_Request_", participant},
          {server, "rr/" + a + "get_resultReply", type + "GetResult_Response_", participant},
          {!server, "rq/" + a + "cancel_goalRequest", "action_msgs::srv::dds_::CancelGoal_Request_", participant},
          {server, "rr/" + a + "cancel_goalReply", "action_msgs::srv::dds_::CancelGoal_Response_", participant},
          {server, "rt/" + a + "feedback", type + "FeedbackMessage_", participant},
          {server, "rt/" + a + "status", "action_msgs::msg::dds_::GoalStatusArray_", participant}};
}

// The node's Explore action (served) and reset service.
std::set<Endpoint> exploreActionAndReset(const std::string& participant) {
  std::set<Endpoint> e = actionEndpoints("/nbv_explorer/explore", "nbv_explorer::action::dds_::Explore_", true, participant);
  e.insert({false, "rq/nbv_explorer/resetRequest", "std_srvs::srv::dds_::Trigger_Request_", participant});
  e.insert({true, "rr/nbv_explorer/resetReply", "std_srvs::srv::dds_::Trigger_Response_", participant});
  return e;
}

const std::string kFjt = "/arm_controller/follow_joint_trajectory";
const std::string kFjtType = "control_msgs::action::dds_::FollowJointTrajectory_";

void print(const char* who, const std::set<Endpoint>& endpoints) {
  for (const Endpoint& e : endpoints)
    std::cout << "[ discover ] " << who << (std::get<0>(e) ? " pub " : " sub ") << std::get<1>(e) << "  "
              << std::get<2>(e) << "\n";
}

struct Cell {
  std::string dir;
  std::unique_ptr<Process> sim, node;
  std::string participant_sim;
};

// The node's run directory's summary once the run has ended (status no longer running).
nlohmann::json finishedSummary(const std::string& run_dir, Process& node, double timeout_s, std::string& why) {
  nlohmann::json s;
  const bool ended = waitUntil(timeout_s, [&] {
    try {
      s = nlohmann::json::parse(slurp(run_dir + "/summary.json"));
      return s.value("status", "running") != "running";
    } catch (const std::exception&) {
      return !node.running();
    }
  });
  if (!ended) why = "the node's run did not end within " + std::to_string(timeout_s) + " s:\n" + node.tail();
  else if (!s.is_object()) why = "the node ended without a run directory's summary:\n" + node.tail();
  return s;
}

std::vector<std::string> nodeArgs(const std::string& run_dir) {
  return {NBV_ROS2_BIN, "--config", kConfig, "--exploration-volume-min", "0.7", "-0.4", "0.4",
          "--exploration-volume-max", "1.3", "0.4", "0.9", "--run-dir", run_dir, "--tf-timeout", "0.5",
          "--cloud-timeout", "2", "--stall-timeout", "1.5", "--velocity-scale", "1.0"};
}

std::vector<std::string> simArgs(const std::string& dir, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {NBV_ROS2_SIM_BIN, "--scene", kScene, "--config", kConfig, "--report", dir + "/judge.json"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The CLI's run of the same scene, config and seed into dir/cli: the reference's summary.
nlohmann::json cliReference(const std::string& dir, std::uint32_t domain) {
  Process cli({NBV_CLI_BIN, "explore", "--quiet", "--no-report", "--scene", kScene, "--config", kConfig, "--out",
               dir + "/cli"},
              dir + "/cli.log", domain);
  if (!waitUntil(120, [&] { return !cli.running(); }))
    throw std::runtime_error("the CLI's reference run did not end in 120 s:\n" + cli.tail());
  return nlohmann::json::parse(slurp(dir + "/cli/summary.json"));
}

TEST(Ros2EndToEnd, ExploresTheSmallSceneWithinTwoPointsOfTheCliWithNoCollision) {
  constexpr std::uint32_t kDomain = 226;  // private to this test
  const std::string dir = tmpDir("ok");
  const nlohmann::json ref = cliReference(dir, kDomain);

  Observer observer(kDomain);
  Process sim(simArgs(dir), dir + "/sim.log", kDomain);
  // The simulator's endpoints first, so the node's are told apart by participant.
  std::string sim_participant;
  ASSERT_TRUE(waitUntil(30, [&] {
    for (const Endpoint& e : observer.poll())
      if (std::get<1>(e) == "rt/joint_states") sim_participant = std::get<3>(e);
    return !sim_participant.empty() && observer.of(sim_participant).size() >= 13;
  })) << "the simulator's 13 endpoints were not discovered in 30 s:\n" << sim.tail();
  Process node(nodeArgs(dir + "/ros2"), dir + "/node.log", kDomain);
  std::string node_participant;
  ASSERT_TRUE(waitUntil(30, [&] {
    for (const Endpoint& e : observer.poll())
      if (std::get<3>(e) != sim_participant) node_participant = std::get<3>(e);
    return !node_participant.empty() && observer.of(node_participant).size() >= 23;
  })) << "the node's 23 endpoints were not discovered in 30 s:\n" << node.tail();

  std::set<Endpoint> want_sim = {
      ros2Endpoint(true, "/cloud", "sensor_msgs/msg/PointCloud2", sim_participant),
      ros2Endpoint(true, "/joint_states", "sensor_msgs/msg/JointState", sim_participant),
      ros2Endpoint(true, "/tf", "tf2_msgs/msg/TFMessage", sim_participant),
      ros2Endpoint(true, "/tf_static", "tf2_msgs/msg/TFMessage", sim_participant),
      ros2Endpoint(false, "/arm_controller/joint_trajectory", "trajectory_msgs/msg/JointTrajectory", sim_participant)};
  std::set<Endpoint> want_node = {
      ros2Endpoint(false, "/cloud", "sensor_msgs/msg/PointCloud2", node_participant),
      ros2Endpoint(false, "/joint_states", "sensor_msgs/msg/JointState", node_participant),
      ros2Endpoint(false, "/tf", "tf2_msgs/msg/TFMessage", node_participant),
      ros2Endpoint(false, "/tf_static", "tf2_msgs/msg/TFMessage", node_participant),
      ros2Endpoint(true, "/arm_controller/joint_trajectory", "trajectory_msgs/msg/JointTrajectory", node_participant),
      ros2Endpoint(true, "/nbv_explorer/octomap", "octomap_msgs/msg/Octomap", node_participant),
      // rmw_cyclonedds' service topics: rq/<service>Request and rr/<service>Reply, with the
      // request and response types' DDS names.
      {false, "rq/nbv_explorer/save_mapRequest", "nbv_explorer::srv::dds_::SaveMap_Request_", node_participant},
      {true, "rr/nbv_explorer/save_mapReply", "nbv_explorer::srv::dds_::SaveMap_Response_", node_participant},
      {false, "rq/nbv_explorer/captureRequest", "nbv_explorer::srv::dds_::Capture_Request_", node_participant},
      {true, "rr/nbv_explorer/captureReply", "nbv_explorer::srv::dds_::Capture_Response_", node_participant},
      {false, "rq/nbv_explorer/next_best_viewRequest", "nbv_explorer::srv::dds_::NextBestView_Request_", node_participant},
      {true, "rr/nbv_explorer/next_best_viewReply", "nbv_explorer::srv::dds_::NextBestView_Response_", node_participant},
      // rmw_cyclonedds' graph announcement: no rt/ prefix (avoid_ros_namespace_conventions).
      {true, "ros_discovery_info", "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_", node_participant}};
  for (const Endpoint& e : exploreActionAndReset(node_participant)) want_node.insert(e);
  for (const Endpoint& e : actionEndpoints(kFjt, kFjtType, true, sim_participant)) want_sim.insert(e);
  print("sim ", observer.of(sim_participant));
  print("node", observer.of(node_participant));
  EXPECT_EQ(observer.of(sim_participant), want_sim);
  EXPECT_EQ(observer.of(node_participant), want_node);

  std::string why;
  const nlohmann::json s = finishedSummary(dir + "/ros2", node, 240, why);
  ASSERT_TRUE(why.empty()) << why;
  ASSERT_EQ(s.value("status", ""), "ok") << node.tail();
  const double known = s["known_fraction"], ref_known = ref["known_fraction"];
  std::cout << "[ e2e      ] nbv_ros2: " << s["iterations"] << " iterations, known " << known << ", "
            << s["stop_reason"] << ", " << s["total_time_s"] << " s; CLI: " << ref["iterations"] << " iterations, known "
            << ref_known << ", " << ref["stop_reason"] << ", " << ref["total_time_s"] << " s\n";
  EXPECT_GE(s["iterations"].get<int>(), 3);
  EXPECT_LE(std::abs(known - ref_known), 0.02) << "ROS 2 " << known << " vs CLI " << ref_known;

  // The map, joined late and transient local, is OctoMap's binary of the run's final map.
  nbv::ros2::TopicSpec octomap{};
  for (const auto& t : nbv::ros2::explorerTopics())
    if (t.ros_name == "/nbv_explorer/octomap") octomap = t;
  octomap.direction = nbv::ros2::Direction::Subscribe;
  const dds_entity_t maps = observer.participant().endpoint(octomap);
  void* samples[1] = {nullptr};
  dds_sample_info_t info;
  int n = 0;
  ASSERT_TRUE(waitUntil(10, [&] { return (n = dds_take(maps, samples, &info, 1, 1)) > 0; }))
      << "no map on rt/nbv_explorer/octomap within 10 s of joining";
  const auto* m = static_cast<const octomap_msgs_msg_dds__Octomap_*>(samples[0]);
  octomap::OcTree final_map(0.1);
  ASSERT_TRUE(final_map.readBinary(dir + "/ros2/final.bt"));
  std::stringstream bytes;
  final_map.writeBinaryData(bytes);
  EXPECT_STREQ(m->id_, "OcTree");
  EXPECT_TRUE(m->binary_);
  EXPECT_EQ(m->resolution_, final_map.getResolution());
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(m->data_._buffer), m->data_._length), bytes.str());
  dds_return_loan(maps, samples, n);

  // save_map as an rmw_cyclonedds client calls it: the request behind the RMW's request header,
  // the reply found by its guid and sequence number. The reply's bytes are read raw and checked
  // against the framing of rmw_cyclonedds' serdata.hpp, not through the generated wrapper.
  {
    const nbv::ros2::RpcType request(nbv_rpc_nbv_explorer_srv_SaveMap_Request__desc,
                                     nbv_explorer_srv_dds__SaveMap_Request__desc);
    const nbv::ros2::RpcType reply(nbv_rpc_nbv_explorer_srv_SaveMap_Response__desc,
                                   nbv_explorer_srv_dds__SaveMap_Response__desc);
    using nbv::ros2::Direction;
    using nbv::ros2::QosProfile;
    auto& p = observer.participant();
    const dds_entity_t replies = p.endpoint("rr/nbv_explorer/save_mapReply", reply.get(), QosProfile::Reliable,
                                            Direction::Subscribe);
    const dds_entity_t requests = p.endpoint("rq/nbv_explorer/save_mapRequest", request.get(),
                                             QosProfile::Reliable, Direction::Publish);
    ASSERT_TRUE(waitUntil(10, [&] {
      dds_publication_matched_status_t st;
      return dds_get_publication_matched_status(requests, &st) == 0 && st.current_count > 0;
    })) << "the node's save_map request reader did not match within 10 s";
    const std::string saved = dir + "/saved.bt";
    nbv_rpc_nbv_explorer_srv_SaveMap_Request_ req{};
    req.guid = 0x0123456789abcdefULL;
    req.seq = 28;
    req.request.path_ = const_cast<char*>(saved.c_str());
    ASSERT_EQ(dds_write(requests, &req), DDS_RETCODE_OK);
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t sinfo;
    ASSERT_TRUE(waitUntil(20, [&] { return dds_takecdr(replies, &sd, 1, &sinfo, DDS_ANY_STATE) == 1; }))
        << "no save_map reply within 20 s:\n" << node.tail();
    std::vector<std::uint8_t> b(ddsi_serdata_size(sd));
    ddsi_serdata_to_ser(sd, 0, b.size(), b.data());
    ddsi_serdata_unref(sd);
    ASSERT_GE(b.size(), 28u);
    std::uint64_t guid;
    std::int64_t seq;
    std::uint32_t length;
    std::memcpy(&guid, &b[4], 8);
    std::memcpy(&seq, &b[12], 8);
    std::memcpy(&length, &b[24], 4);
    EXPECT_EQ(b[0], 0x00);  // CDR, little endian
    EXPECT_EQ(b[1], 0x01);
    EXPECT_EQ(guid, req.guid);
    EXPECT_EQ(seq, req.seq);
    EXPECT_EQ(b[20], 1) << "ok";
    const std::string message(reinterpret_cast<const char*>(&b[28]), std::min<std::size_t>(length, b.size() - 28));
    EXPECT_EQ(message, std::string("wrote " + saved).append(1, '\0'));
    octomap::OcTree saved_map(0.1);
    ASSERT_TRUE(saved_map.readBinary(saved)) << "save_map wrote no map";
    std::stringstream saved_bytes;
    saved_map.writeBinaryData(saved_bytes);
    EXPECT_EQ(saved_bytes.str(), bytes.str()) << "the saved map is not the run's final map";
  }

  EXPECT_EQ(node.stop(), 0) << node.tail();
  sim.stop();
  const nlohmann::json judge = nlohmann::json::parse(slurp(dir + "/judge.json"));
  std::cout << "[ e2e      ] judge: " << judge.dump() << "\n";
  EXPECT_EQ(judge["collisions"], 0);
  EXPECT_GT(judge["states_checked"].get<int>(), 0);
  EXPECT_GE(judge["trajectories"]["executed"].get<int>(), 3);
}

// A failure of the world ends the run as the ROS 1 node ends it: sensor_failure, the camera's
// reason named in the node's words.
void expectSensorFailure(std::uint32_t domain, const std::string& name, const std::vector<std::string>& sim_flags,
                         const std::string& named) {
  const std::string dir = tmpDir(name);
  Process sim(simArgs(dir, sim_flags), dir + "/sim.log", domain);
  Process node(nodeArgs(dir + "/ros2"), dir + "/node.log", domain);
  std::string why;
  const nlohmann::json s = finishedSummary(dir + "/ros2", node, 60, why);
  ASSERT_TRUE(why.empty()) << why;
  EXPECT_EQ(s.value("stop_reason", ""), "sensor_failure") << node.tail();
  EXPECT_EQ(s.value("status", ""), "failed");
  EXPECT_NE(node.tail().find(named), std::string::npos) << "expected '" << named << "' in:\n" << node.tail();
  EXPECT_EQ(node.stop(), 3) << "a failed run's exit code";
}

// Advisor mode over the wire: the user's motion stack moves the arm; capture waits for the joints
// to settle and integrates one frame. Called as an rmw_cyclonedds client calls a service. Then the
// test, as the user's stack, sends next_best_view's path to the controller; with
// --capture-while-moving the node integrates frames while the arm moves.
TEST(Ros2EndToEnd, AdvisorCaptureIntegratesAFrameOverTheWire) {
  constexpr std::uint32_t kDomain = 225;  // private to this test
  const std::string dir = tmpDir("advisor");
  Process sim(simArgs(dir), dir + "/sim.log", kDomain);
  std::vector<std::string> args = nodeArgs(dir + "/ros2");
  args.push_back("--advisor");
  args.push_back("--capture-while-moving");
  Process node(args, dir + "/node.log", kDomain);
  nbv::ros2::Participant client(kDomain, kLoopback);
  const nbv::ros2::RpcType request(nbv_rpc_nbv_explorer_srv_Capture_Request__desc,
                                   nbv_explorer_srv_dds__Capture_Request__desc);
  const nbv::ros2::RpcType reply(nbv_rpc_nbv_explorer_srv_Capture_Response__desc,
                                 nbv_explorer_srv_dds__Capture_Response__desc);
  using nbv::ros2::Direction;
  using nbv::ros2::QosProfile;
  const dds_entity_t replies =
      client.endpoint("rr/nbv_explorer/captureReply", reply.get(), QosProfile::Reliable, Direction::Subscribe);
  const dds_entity_t requests =
      client.endpoint("rq/nbv_explorer/captureRequest", request.get(), QosProfile::Reliable, Direction::Publish);
  ASSERT_TRUE(waitUntil(30, [&] {
    dds_publication_matched_status_t st;
    return dds_get_publication_matched_status(requests, &st) == 0 && st.current_count > 0;
  })) << "the node's capture request reader did not match within 30 s:\n" << node.tail();
  double known_before = 0;
  std::int64_t seq = 0;
  const auto ready_by = Clock::now() + std::chrono::seconds(30);
  for (int k = 1; k <= 2; ++k) {
    SCOPED_TRACE("capture " + std::to_string(k));
    nbv_rpc_nbv_explorer_srv_Capture_Request_ req{};
    req.guid = 0xfeedULL;
    req.seq = ++seq;
    req.request.settle_s_ = 0.2;
    ASSERT_EQ(dds_write(requests, &req), DDS_RETCODE_OK);
    void* samples[1] = {nullptr};
    dds_sample_info_t info;
    ASSERT_TRUE(waitUntil(30, [&] { return dds_take(replies, samples, &info, 1, 1) == 1; }))
        << "no capture reply within 30 s:\n" << node.tail();
    const auto* r = static_cast<const nbv_rpc_nbv_explorer_srv_Capture_Response_*>(samples[0]);
    // The server answers from the start; until the node has its tf and joint_states it says so.
    if (!r->response.ok_ && std::string(r->response.message_).rfind("not ready", 0) == 0 && Clock::now() < ready_by) {
      dds_return_loan(replies, samples, 1);
      --k;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    EXPECT_EQ(r->guid, req.guid);
    EXPECT_EQ(r->seq, seq);
    EXPECT_TRUE(r->response.ok_) << r->response.message_;
    EXPECT_STREQ(r->response.header_.frame_id_, "world");
    EXPECT_GE(r->response.known_fraction_, known_before);
    if (k == 1) {
      EXPECT_GT(r->response.known_fraction_, 0.0);
    }
    if (k == 1) {
      EXPECT_GT(r->response.revealed_voxels_, 0u);
    }
    EXPECT_GT(r->response.camera_pose_.position_.z_, 0.0);
    std::cout << "[ advisor  ] capture " << k << ": " << r->response.message_ << "\n";
    known_before = r->response.known_fraction_;
    dds_return_loan(replies, samples, 1);
  }

  // next_best_view: the ranked candidates and the planned path to the best reachable one.
  const nbv::ros2::RpcType nbv_request(nbv_rpc_nbv_explorer_srv_NextBestView_Request__desc,
                                       nbv_explorer_srv_dds__NextBestView_Request__desc);
  const nbv::ros2::RpcType nbv_reply(nbv_rpc_nbv_explorer_srv_NextBestView_Response__desc,
                                     nbv_explorer_srv_dds__NextBestView_Response__desc);
  const dds_entity_t nbv_replies =
      client.endpoint("rr/nbv_explorer/next_best_viewReply", nbv_reply.get(), QosProfile::Reliable, Direction::Subscribe);
  const dds_entity_t nbv_requests =
      client.endpoint("rq/nbv_explorer/next_best_viewRequest", nbv_request.get(), QosProfile::Reliable, Direction::Publish);
  ASSERT_TRUE(waitUntil(10, [&] {
    dds_publication_matched_status_t st;
    return dds_get_publication_matched_status(nbv_requests, &st) == 0 && st.current_count > 0;
  })) << "the node's next_best_view request reader did not match within 10 s";
  nbv_rpc_nbv_explorer_srv_NextBestView_Request_ ask{};
  ask.guid = 0xbeefULL;
  ask.seq = 7;
  ask.request.max_candidates_ = 3;
  ask.request.plan_path_ = true;
  ASSERT_EQ(dds_write(nbv_requests, &ask), DDS_RETCODE_OK);
  void* got[1] = {nullptr};
  dds_sample_info_t got_info;
  ASSERT_TRUE(waitUntil(60, [&] { return dds_take(nbv_replies, got, &got_info, 1, 1) == 1; }))
      << "no next_best_view reply within 60 s:\n" << node.tail();
  const auto* v = static_cast<const nbv_rpc_nbv_explorer_srv_NextBestView_Response_*>(got[0]);
  EXPECT_EQ(v->guid, ask.guid);
  EXPECT_EQ(v->seq, ask.seq);
  ASSERT_TRUE(v->response.ok_) << v->response.message_;
  const std::uint32_t n = v->response.poses_._length;
  EXPECT_GE(n, 1u);
  EXPECT_EQ(v->response.scores_._length, n);
  EXPECT_EQ(v->response.utilities_._length, n);
  EXPECT_EQ(v->response.joint_names_._length, 6u);
  EXPECT_EQ(v->response.joint_positions_._length, 6 * n);
  for (std::uint32_t i = 1; i < n; ++i) EXPECT_GE(v->response.utilities_._buffer[i - 1], v->response.utilities_._buffer[i]);
  ASSERT_GE(v->response.path_candidate_, 0) << v->response.message_;
  EXPECT_LT(static_cast<std::uint32_t>(v->response.path_candidate_), n);
  EXPECT_GE(v->response.path_.points_._length, 2u);
  EXPECT_EQ(v->response.path_.joint_names_._length, 6u);
  std::cout << "[ advisor  ] next_best_view: " << v->response.message_ << "; " << n << " returned, path of "
            << v->response.path_.points_._length << " points to candidate " << v->response.path_candidate_ << "\n";
  const nbv::ros2::Writer command(client, nbv::ros2::topicSpec(nbv::ros2::explorerTopics(), "/arm_controller/joint_trajectory"));
  ASSERT_TRUE(command.waitForReaders(1, 10)) << "the simulator's controller did not match within 10 s";
  command.write(&v->response.path_);
  dds_return_loan(nbv_replies, got, 1);
  ASSERT_TRUE(waitUntil(60, [&] {
    try {
      return nlohmann::json::parse(slurp(dir + "/judge.json"))["trajectories"]["executed"].get<int>() >= 1;
    } catch (const std::exception&) {
      return false;
    }
  })) << "the simulator did not execute the path within 60 s:\n" << sim.tail();
  EXPECT_EQ(node.stop(), 0) << node.tail();
  const std::string log = node.tail();
  const std::size_t at = log.find("capture_while_moving: ");
  ASSERT_NE(at, std::string::npos) << log;
  const int frames = std::atoi(log.c_str() + at + std::strlen("capture_while_moving: "));
  std::cout << "[ advisor  ] capture_while_moving: " << frames << " frames integrated while the arm moved\n";
  EXPECT_GE(frames, 1) << log;
}

TEST(Ros2EndToEnd, NoCameraTransformIsASensorFailureNamingTheFrames) {
  expectSensorFailure(227, "no_tf", {"--no-tf"}, "no transform from 'camera_optical_frame' to 'world'");
}

TEST(Ros2EndToEnd, CloudsWithNoFinitePointAreASensorFailureNamed) {
  expectSensorFailure(228, "nan", {"--nan-clouds"}, "has no finite point");
}

// The arm as a FollowJointTrajectory client of the controller (--trajectory-action), served by the
// simulator's joint_trajectory_controller stand-in: the same exploration as on the topic.
TEST(Ros2EndToEnd, FollowJointTrajectoryClientExploresWithinTwoPointsOfTheCli) {
  constexpr std::uint32_t kDomain = 221;  // private to this test
  const std::string dir = tmpDir("fjt");
  const nlohmann::json ref = cliReference(dir, kDomain);
  Observer observer(kDomain);
  Process sim(simArgs(dir), dir + "/sim.log", kDomain);
  std::vector<std::string> args = nodeArgs(dir + "/ros2");
  args.insert(args.end(), {"--trajectory-action", kFjt});
  Process node(args, dir + "/node.log", kDomain);
  std::string node_participant;
  std::set<Endpoint> want;
  ASSERT_TRUE(waitUntil(30, [&] {
    for (const Endpoint& e : observer.poll())
      if (std::get<1>(e) == "rt/nbv_explorer/octomap") node_participant = std::get<3>(e);
    if (node_participant.empty()) return false;
    want = actionEndpoints(kFjt, kFjtType, false, node_participant);
    const std::set<Endpoint> seen = observer.of(node_participant);
    return std::includes(seen.begin(), seen.end(), want.begin(), want.end());
  })) << "the node's FollowJointTrajectory client endpoints were not all discovered in 30 s:\n" << node.tail();
  std::set<Endpoint> seen_client;
  for (const Endpoint& e : observer.of(node_participant))
    if (std::get<1>(e).find("follow_joint_trajectory") != std::string::npos) seen_client.insert(e);
  print("node", seen_client);
  EXPECT_EQ(seen_client, want);
  std::string why;
  const nlohmann::json s = finishedSummary(dir + "/ros2", node, 240, why);
  ASSERT_TRUE(why.empty()) << why;
  ASSERT_EQ(s.value("status", ""), "ok") << node.tail();
  const double known = s["known_fraction"], ref_known = ref["known_fraction"];
  std::cout << "[ fjt      ] nbv_ros2 by FollowJointTrajectory: " << s["iterations"] << " iterations, known " << known
            << ", " << s["stop_reason"] << "; CLI: known " << ref_known << "\n";
  EXPECT_GE(s["iterations"].get<int>(), 3);
  EXPECT_LE(std::abs(known - ref_known), 0.02) << "ROS 2 " << known << " vs CLI " << ref_known;
  EXPECT_EQ(node.stop(), 0) << node.tail();
  sim.stop();
  const nlohmann::json judge = nlohmann::json::parse(slurp(dir + "/judge.json"));
  std::cout << "[ fjt      ] judge: " << judge.dump() << "\n";
  EXPECT_EQ(judge["collisions"], 0);
  EXPECT_GE(judge["trajectories"]["executed"].get<int>(), 3);
  EXPECT_EQ(judge["trajectories"]["rejected"], 0);
  EXPECT_EQ(judge["trajectories"]["action_goals"], judge["trajectories"]["executed"]) << "every motion a goal";
}

// The controller aborts every goal (PATH_TOLERANCE_VIOLATED): an arm failure, the controller's
// error named.
TEST(Ros2EndToEnd, AbortedTrajectoryGoalsAreAnArmFailureNamingTheControllersError) {
  constexpr std::uint32_t kDomain = 220;  // private to this test
  const std::string dir = tmpDir("fjt_abort");
  Process sim(simArgs(dir, {"--abort-trajectories"}), dir + "/sim.log", kDomain);
  std::vector<std::string> args = nodeArgs(dir + "/ros2");
  args.insert(args.end(), {"--trajectory-action", kFjt});
  Process node(args, dir + "/node.log", kDomain);
  std::string why;
  const nlohmann::json s = finishedSummary(dir + "/ros2", node, 120, why);
  ASSERT_TRUE(why.empty()) << why;
  EXPECT_EQ(s.value("stop_reason", ""), "arm_failure") << node.tail();
  const std::string named = "ended the trajectory goal on /arm_controller/follow_joint_trajectory aborted "
                            "(FollowJointTrajectory error_code -4: nbv_ros2_sim --abort-trajectories";
  EXPECT_NE(node.tail().find(named), std::string::npos) << "expected '" << named << "' in:\n" << node.tail();
  EXPECT_EQ(node.stop(), 3) << "a failed run's exit code";
}

// --- The Explore action (nbv_ros2 --wait-for-goals) as an rclcpp_action client drives it ---------

NBV_ROS2_ACTION_TRAITS(Explore, nbv_explorer, Explore);
using ExploreClient = nbv::ros2::ActionClient<Explore>;
using nbv::ros2::GoalStatus;

// The sim and a node waiting for goals on `domain`, and an Explore client. One Cyclone domain per
// process: the client joins on `on` when the test has a participant already (the observer's).
struct GoalCell {
  GoalCell(std::uint32_t domain, const std::string& name, const std::vector<std::string>& sim_flags = {},
           nbv::ros2::Participant* on = nullptr)
      : dir(tmpDir(name)),
        sim(simArgs(dir, sim_flags), dir + "/sim.log", domain),
        node(goalArgs(dir), dir + "/node.log", domain),
        own(on ? nullptr : std::make_unique<nbv::ros2::Participant>(domain, kLoopback)),
        client_participant(on ? *on : *own),
        client(client_participant, "/nbv_explorer/explore") {}
  static std::vector<std::string> goalArgs(const std::string& dir) {
    std::vector<std::string> a = nodeArgs(dir + "/ros2");
    a.push_back("--wait-for-goals");
    return a;
  }
  // Sends a goal until the node, once it has its tf and joint_states, accepts one.
  nbv::ros2::GoalId accepted(std::uint32_t max_iterations) {
    Explore::Goal goal{};
    goal.config_overrides_yaml_ = const_cast<char*>("");
    goal.max_iterations_ = max_iterations;
    const auto end = Clock::now() + std::chrono::seconds(40);
    while (Clock::now() < end) {
      if (!client.serverReady()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        continue;
      }
      const nbv::ros2::GoalId id = client.sendGoal(goal);
      std::optional<bool> ok;
      if (!waitUntil(10, [&] { return (ok = client.accepted()).has_value(); })) break;
      if (*ok) return id;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // not ready yet: rejected
    }
    ADD_FAILURE() << "no Explore goal accepted within 40 s:\n" << node.tail();
    return {};
  }
  // The goal's result (get_result, answered when the goal ends), its feedback stages meanwhile.
  bool result(const nbv::ros2::GoalId& id, double timeout_s, std::uint8_t& status, nlohmann::json& summary,
              std::string& stop_reason, double& known, std::vector<std::string>* stages = nullptr) {
    client.requestResult(id);
    return waitUntil(timeout_s, [&] {
      if (stages) client.takeFeedback(id, [&](const Explore::Feedback& f) { stages->push_back(f.stage_); });
      return client.takeResult([&](const Explore::GetResultResponse& r) {
        status = r.response.status_;
        stop_reason = r.response.result_.stop_reason_;
        known = r.response.result_.known_fraction_;
        summary = nlohmann::json::parse(r.response.result_.summary_json_);
      });
    });
  }
  std::string dir;
  Process sim, node;
  std::unique_ptr<nbv::ros2::Participant> own;
  nbv::ros2::Participant& client_participant;
  ExploreClient client;
};

TEST(Ros2Action, ExploreGoalEndsWithinTwoPointsOfTheCliWithFeedbackAndTheNamesOnTheWire) {
  constexpr std::uint32_t kDomain = 224;  // private to this test
  Observer observer(kDomain);
  GoalCell cell(kDomain, "action", {}, &observer.participant());
  const std::string& dir = cell.dir;
  const nlohmann::json ref = cliReference(dir, kDomain);

  const nbv::ros2::GoalId id = cell.accepted(0);
  ASSERT_FALSE(testing::Test::HasFailure());
  // The action's endpoints from Cyclone's discovery, against rcl_action's and rmw's rules.
  std::string node_participant;
  std::set<Endpoint> want;
  ASSERT_TRUE(waitUntil(20, [&] {
    for (const Endpoint& e : observer.poll())
      if (std::get<1>(e) == "rt/nbv_explorer/explore/_action/status" && std::get<0>(e)) node_participant = std::get<3>(e);
    if (node_participant.empty()) return false;
    want = exploreActionAndReset(node_participant);
    const std::set<Endpoint> seen = observer.of(node_participant);
    return std::includes(seen.begin(), seen.end(), want.begin(), want.end());
  })) << "the node's action and reset endpoints were not all discovered in 20 s";
  std::set<Endpoint> seen_action;
  for (const Endpoint& e : observer.of(node_participant))
    if (want.count(e)) seen_action.insert(e);
  print("node", seen_action);
  EXPECT_EQ(seen_action, want);

  std::uint8_t status = 0;
  nlohmann::json summary;
  std::string stop_reason;
  double known = 0;
  std::vector<std::string> stages;
  ASSERT_TRUE(cell.result(id, 240, status, summary, stop_reason, known, &stages))
      << "no get_result reply within 240 s:\n" << cell.node.tail();
  EXPECT_EQ(static_cast<GoalStatus>(status), GoalStatus::Succeeded) << stop_reason << "\n" << cell.node.tail();
  EXPECT_EQ(cell.client.status(id), GoalStatus::Succeeded) << "the status topic's last word on the goal";
  const double ref_known = ref["known_fraction"];
  std::cout << "[ action   ] nbv_ros2 goal: " << summary["iterations"] << " iterations, known " << known << ", "
            << stop_reason << ", " << stages.size() << " feedback messages; CLI: " << ref["iterations"]
            << " iterations, known " << ref_known << ", " << ref["stop_reason"] << "\n";
  // The same map as the CLI's; the stop rule may fire on the last iteration either way (seen here:
  // known fractions equal, the CLI's score_below_threshold and the goal's max_iterations at 4).
  EXPECT_TRUE(stop_reason == "score_below_threshold" || stop_reason == "max_iterations") << stop_reason;
  EXPECT_LE(std::abs(known - ref_known), 0.02) << "ROS 2 goal " << known << " vs CLI " << ref_known;
  EXPECT_EQ(summary.value("status", ""), "ok");
  EXPECT_TRUE(std::filesystem::exists(dir + "/ros2/goal_1/summary.json")) << "the goal's run directory";
  ASSERT_FALSE(stages.empty()) << "no feedback on rt/nbv_explorer/explore/_action/feedback";
  EXPECT_EQ(stages.front(), "start");
  EXPECT_NE(std::find(stages.begin(), stages.end(), "move"), stages.end());
  EXPECT_EQ(std::count(stages.begin(), stages.end(), "iteration"), summary["iterations"].get<int>());
  EXPECT_EQ(cell.node.stop(), 0) << cell.node.tail();
}

// The arm's joints as the simulator publishes them.
class JointWatch {
 public:
  explicit JointWatch(nbv::ros2::Participant& p) {
    nbv::ros2::TopicSpec spec = nbv::ros2::topicSpec(nbv::ros2::explorerTopics(), "/joint_states");
    reader_ = p.endpoint(spec);
  }
  std::vector<double> latest() {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    int n;
    while ((n = dds_take(reader_, samples, infos, 16, 16)) > 0) {
      for (int i = 0; i < n; ++i) {
        const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[i]);
        if (infos[i].valid_data) q_.assign(m->position_._buffer, m->position_._buffer + m->position_._length);
      }
      dds_return_loan(reader_, samples, n);
    }
    return q_;
  }

 private:
  dds_entity_t reader_;
  std::vector<double> q_;
};

double maxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return a.size() == b.size() ? d : 1e9;
}

template <class Req, class Res>
std::pair<bool, std::string> call(nbv::ros2::Participant& p, const std::string& service, const nbv::ros2::RpcType& rq,
                                  const nbv::ros2::RpcType& rr, const Req& req,
                                  const std::function<std::pair<bool, std::string>(const Res&)>& read) {
  using nbv::ros2::Direction;
  using nbv::ros2::QosProfile;
  const auto topics = nbv::ros2::ddsServiceTopics(service);
  const dds_entity_t replies = p.endpoint(topics.reply, rr.get(), QosProfile::Reliable, Direction::Subscribe);
  const dds_entity_t requests = p.endpoint(topics.request, rq.get(), QosProfile::Reliable, Direction::Publish);
  if (!waitUntil(10, [&] {
        dds_publication_matched_status_t st;
        dds_subscription_matched_status_t rt;
        return dds_get_publication_matched_status(requests, &st) == 0 && st.current_count > 0 &&
               dds_get_subscription_matched_status(replies, &rt) == 0 && rt.current_count > 0;
      }))
    return {false, service + ": the node's request reader or reply writer did not match within 10 s"};
  dds_write(requests, &req);
  void* samples[1] = {nullptr};
  dds_sample_info_t info;
  if (!waitUntil(20, [&] { return dds_take(replies, samples, &info, 1, 1) == 1; }))
    return {false, service + ": no reply within 20 s"};
  const auto out = read(*static_cast<const Res*>(samples[0]));
  dds_return_loan(replies, samples, 1);
  dds_delete(requests);
  dds_delete(replies);
  return out;
}

std::pair<bool, std::string> reset(nbv::ros2::Participant& p) {
  static const nbv::ros2::RpcType rq(nbv_rpc_std_srvs_srv_Trigger_Request__desc, std_srvs_srv_dds__Trigger_Request__desc);
  static const nbv::ros2::RpcType rr(nbv_rpc_std_srvs_srv_Trigger_Response__desc, std_srvs_srv_dds__Trigger_Response__desc);
  nbv_rpc_std_srvs_srv_Trigger_Request_ req{};
  req.guid = 0x5e7ULL;
  req.seq = 1;
  return call<nbv_rpc_std_srvs_srv_Trigger_Request_, nbv_rpc_std_srvs_srv_Trigger_Response_>(
      p, "/nbv_explorer/reset", rq, rr, req, [](const nbv_rpc_std_srvs_srv_Trigger_Response_& r) {
        return std::pair<bool, std::string>(r.response.success_, r.response.message_);
      });
}

std::pair<bool, std::string> saveMap(nbv::ros2::Participant& p, const std::string& path) {
  static const nbv::ros2::RpcType rq(nbv_rpc_nbv_explorer_srv_SaveMap_Request__desc, nbv_explorer_srv_dds__SaveMap_Request__desc);
  static const nbv::ros2::RpcType rr(nbv_rpc_nbv_explorer_srv_SaveMap_Response__desc, nbv_explorer_srv_dds__SaveMap_Response__desc);
  nbv_rpc_nbv_explorer_srv_SaveMap_Request_ req{};
  req.guid = 0x5a7eULL;
  req.seq = 1;
  req.request.path_ = const_cast<char*>(path.c_str());
  return call<nbv_rpc_nbv_explorer_srv_SaveMap_Request_, nbv_rpc_nbv_explorer_srv_SaveMap_Response_>(
      p, "/nbv_explorer/save_map", rq, rr, req, [](const nbv_rpc_nbv_explorer_srv_SaveMap_Response_& r) {
        return std::pair<bool, std::string>(r.response.ok_, r.response.message_);
      });
}

// A cancel during a motion: the arm had moved, stops at once (not at the end of its path), and the
// goal ends canceled ("preempted") with stop reason interrupted. Reset is refused while the goal
// runs and clears the map after it.
TEST(Ros2Action, CanceledGoalStopsTheArmAndEndsCanceledAndResetClearsTheMap) {
  constexpr std::uint32_t kDomain = 223;  // private to this test
  GoalCell cell(kDomain, "cancel");
  JointWatch joints(cell.client_participant);
  const nbv::ros2::GoalId id = cell.accepted(0);
  ASSERT_FALSE(testing::Test::HasFailure());
  ASSERT_TRUE(waitUntil(20, [&] { return !joints.latest().empty(); })) << "no /joint_states within 20 s";
  const std::vector<double> start = joints.latest();
  // Wait for the first motion (feedback stage "move") and for the arm to be under way.
  bool moving = false;
  ASSERT_TRUE(waitUntil(120, [&] {
    cell.client.takeFeedback(id, [&](const Explore::Feedback& f) { moving = moving || std::string(f.stage_) == "move"; });
    return moving && maxDiff(joints.latest(), start) > 0.02;
  })) << "the arm did not start its first motion within 120 s:\n" << cell.node.tail();
  const auto busy = reset(cell.client_participant);
  EXPECT_FALSE(busy.first);
  EXPECT_NE(busy.second.find("busy"), std::string::npos) << busy.second;
  cell.client.cancel(id);
  std::optional<nbv::ros2::CancelCode> code;
  ASSERT_TRUE(waitUntil(10, [&] { return (code = cell.client.cancelReply()).has_value(); }))
      << "no cancel_goal reply within 10 s";
  EXPECT_EQ(*code, nbv::ros2::CancelCode::None);
  std::uint8_t status = 0;
  nlohmann::json summary;
  std::string stop_reason;
  double known = 0;
  ASSERT_TRUE(cell.result(id, 30, status, summary, stop_reason, known))
      << "no get_result reply within 30 s of the cancel:\n" << cell.node.tail();
  EXPECT_EQ(static_cast<GoalStatus>(status), GoalStatus::Canceled) << stop_reason << "\n" << cell.node.tail();
  EXPECT_EQ(stop_reason, "interrupted");
  // Stopped: the joints hold still once the goal has ended.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::vector<double> after = joints.latest();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_LT(maxDiff(joints.latest(), after), 1e-6) << "the arm kept moving after the canceled goal ended";
  EXPECT_NE(cell.node.tail().find("stopped: the goal was canceled"), std::string::npos) << cell.node.tail();
  std::cout << "[ action   ] canceled after moving " << maxDiff(after, start) << " rad (largest joint), "
            << summary["iterations"] << " iterations\n";

  const std::string bt = cell.dir + "/before_reset.bt";
  const auto saved = saveMap(cell.client_participant, bt);
  EXPECT_TRUE(saved.first) << saved.second;
  const auto cleared = reset(cell.client_participant);
  EXPECT_TRUE(cleared.first) << cleared.second;
  EXPECT_EQ(cleared.second, "map and exploration state cleared");
  const auto after_reset = saveMap(cell.client_participant, cell.dir + "/after_reset.bt");
  EXPECT_FALSE(after_reset.first);
  EXPECT_NE(after_reset.second.find("no map yet"), std::string::npos) << after_reset.second;
  EXPECT_EQ(cell.node.stop(), 0) << cell.node.tail();
}

// A controller that drops every trajectory: the goal ends aborted, arm_failure, the stall named.
TEST(Ros2Action, DroppedTrajectoriesAbortTheGoalNamingTheStall) {
  constexpr std::uint32_t kDomain = 222;  // private to this test
  GoalCell cell(kDomain, "abort", {"--drop-commands"});
  const nbv::ros2::GoalId id = cell.accepted(0);
  ASSERT_FALSE(testing::Test::HasFailure());
  std::uint8_t status = 0;
  nlohmann::json summary;
  std::string stop_reason;
  double known = 0;
  ASSERT_TRUE(cell.result(id, 120, status, summary, stop_reason, known))
      << "no get_result reply within 120 s:\n" << cell.node.tail();
  EXPECT_EQ(static_cast<GoalStatus>(status), GoalStatus::Aborted) << stop_reason;
  EXPECT_EQ(stop_reason, "arm_failure") << cell.node.tail();
  EXPECT_NE(summary.dump().find("no progress along the path"), std::string::npos) << summary.dump();
  EXPECT_EQ(cell.node.stop(), 0) << cell.node.tail();
}

}  // namespace

// The same loop with the camera as a depth camera: the simulator publishes each frame as a
// 16UC1 sensor_msgs/Image with its CameraInfo, and the node (--depth-image, the ROS 1 node's
// ~depth_image) reads those instead of the cloud. Within 2 points of the CLI, no collision.
TEST(Ros2EndToEnd, DepthImagesExploreWithinTwoPointsOfTheCliWithNoCollision) {
  constexpr std::uint32_t kDomain = 201;  // private to this test
  const std::string dir = tmpDir("depth");
  const nlohmann::json ref = cliReference(dir, kDomain);
  ASSERT_TRUE(ref.is_object());
  Observer observer(kDomain);
  Process sim(simArgs(dir, {"--depth-images", "16UC1"}), dir + "/sim.log", kDomain);
  std::vector<std::string> args = nodeArgs(dir + "/ros2");
  args.push_back("--depth-image");
  Process node(args, dir + "/node.log", kDomain);
  std::string why;
  const nlohmann::json s = finishedSummary(dir + "/ros2", node, 240, why);
  ASSERT_TRUE(why.empty()) << why;
  ASSERT_EQ(s.value("status", ""), "ok") << node.tail();
  const double known = s["known_fraction"], ref_known = ref["known_fraction"];
  std::cout << "[ e2e      ] nbv_ros2 --depth-image: " << s["iterations"] << " iterations, known " << known
            << "; CLI: " << ref["iterations"] << " iterations, known " << ref_known << "\n";
  EXPECT_GE(s["iterations"].get<int>(), 3);
  EXPECT_LE(std::abs(known - ref_known), 0.02) << "ROS 2 depth images " << known << " vs CLI " << ref_known;
  // The node read the images, not the clouds: its readers, as discovery shows them.
  std::set<std::string> node_readers;
  for (const Endpoint& e : observer.poll())
    if (!std::get<0>(e) && std::get<2>(e).rfind("sensor_msgs::msg::dds_::", 0) == 0) node_readers.insert(std::get<1>(e));
  EXPECT_EQ(node_readers, (std::set<std::string>{"rt/depth/image", "rt/depth/camera_info", "rt/joint_states"}));
  EXPECT_EQ(node.stop(), 0) << node.tail();
  sim.stop();
  const nlohmann::json judge = nlohmann::json::parse(slurp(dir + "/judge.json"));
  EXPECT_EQ(judge["collisions"], 0);
  EXPECT_GE(judge["trajectories"]["executed"].get<int>(), 3);
}

// The node as `ros2 node list` finds it: rmw_dds_common/msg/ParticipantEntitiesInfo on
// ros_discovery_info (rmw_cyclonedds' graph), decoded here and held against Cyclone's own
// discovery of the node's participant, readers and writers; started with ROS 2's remapping
// arguments, whose names must be the ones on the wire. No simulator: the node's endpoints exist
// while it waits for tf.
TEST(Ros2EndToEnd, RosDiscoveryInfoNamesTheNodeAndItsRemappedEndpoints) {
  constexpr std::uint32_t kDomain = 202;  // private to this test
  const std::string dir = tmpDir("discovery_info");
  Observer observer(kDomain);
  std::vector<std::string> args = nodeArgs(dir + "/ros2");
  for (const char* a : {"--robot-tf-timeout", "60", "--ros-args", "-r", "__ns:=/cell_1", "-r", "__node:=explorer", "-r",
                        "cloud:=/camera/depth/points", "-r", "~/octomap:=/map", "--"})
    args.push_back(a);
  Process node(args, dir + "/node.log", kDomain);
  std::string node_participant;
  ASSERT_TRUE(waitUntil(30, [&] {
    for (const Endpoint& e : observer.poll())
      if (std::get<1>(e) == "rt/camera/depth/points") node_participant = std::get<3>(e);
    return !node_participant.empty() && observer.of(node_participant).size() >= 13;
  })) << "the node's endpoints (with the remapped cloud topic) were not discovered in 30 s:\n" << node.tail();
  // Remapping and the namespace as they are on the wire: relative names in /cell_1, private ones
  // under /cell_1/explorer, tf absolute, the two rules applied.
  std::set<std::string> topics;
  for (const Endpoint& e : observer.of(node_participant)) topics.insert(std::get<1>(e));
  for (const char* t : {"rt/camera/depth/points", "rt/map", "rt/cell_1/joint_states", "rt/tf", "rt/tf_static",
                        "rt/cell_1/arm_controller/joint_trajectory", "rq/cell_1/explorer/save_mapRequest",
                        "rr/cell_1/explorer/captureReply", "ros_discovery_info"})
    EXPECT_EQ(topics.count(t), 1u) << t;
  EXPECT_EQ(topics.count("rt/cloud"), 0u);
  EXPECT_EQ(topics.count("rt/nbv_explorer/octomap"), 0u);

  const dds_entity_t info_reader = observer.participant().endpoint(
      "ros_discovery_info", &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
      nbv::ros2::QosProfile::TransientLocal, nbv::ros2::Direction::Subscribe);
  auto gidText = [](const rmw_dds_common_msg_dds__Gid_& g) {
    return std::string(reinterpret_cast<const char*>(g.data_), 24);
  };
  const std::string zeros(8, '\0');
  std::string ns, name, participant_gid;
  std::set<std::string> reader_gids, writer_gids;
  // The latest sample of the node's participant (it republishes as endpoints are made).
  ASSERT_TRUE(waitUntil(20, [&] {
    void* samples[8] = {nullptr};
    dds_sample_info_t infos[8];
    const int n = dds_take(info_reader, samples, infos, 8, 8);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* m = static_cast<const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_*>(samples[i]);
      if (gidText(m->gid_).substr(0, 12) != node_participant || m->node_entities_info_seq_._length != 1) continue;
      const auto& nd = m->node_entities_info_seq_._buffer[0];
      participant_gid = gidText(m->gid_);
      ns = nd.node_namespace_;
      name = nd.node_name_;
      reader_gids.clear();
      writer_gids.clear();
      for (std::uint32_t k = 0; k < nd.reader_gid_seq_._length; ++k) reader_gids.insert(gidText(nd.reader_gid_seq_._buffer[k]));
      for (std::uint32_t k = 0; k < nd.writer_gid_seq_._length; ++k) writer_gids.insert(gidText(nd.writer_gid_seq_._buffer[k]));
    }
    if (n > 0) dds_return_loan(info_reader, samples, n);
    return reader_gids.size() + writer_gids.size() + 1 >= observer.of(node_participant).size();
  })) << "no complete ParticipantEntitiesInfo of the node on ros_discovery_info within 20 s";
  EXPECT_EQ(ns, "/cell_1");
  EXPECT_EQ(name, "explorer");
  // rmw_cyclonedds' gid: the 16-byte GUID (here the participant's: prefix + entity id 0x1c1), zeros after.
  EXPECT_EQ(participant_gid, node_participant + std::string("\x00\x00\x01\xc1", 4) + zeros);
  // Every reader and writer of the node, as Cyclone's discovery has them, except the discovery
  // writer itself (rmw_cyclonedds lists no entity of its own graph machinery).
  std::set<std::string> want_readers, want_writers;
  for (const auto& [topic, guid] : observer.guids(node_participant, false)) want_readers.insert(guid + zeros);
  for (const auto& [topic, guid] : observer.guids(node_participant, true))
    if (topic != "ros_discovery_info") want_writers.insert(guid + zeros);
  std::cout << "[ e2e      ] ros_discovery_info: node " << ns << "/" << name << ", " << reader_gids.size()
            << " readers, " << writer_gids.size() << " writers; discovery: " << want_readers.size() << " readers, "
            << want_writers.size() << " writers\n";
  EXPECT_EQ(reader_gids, want_readers);
  EXPECT_EQ(writer_gids, want_writers);
  node.stop();
}

// ROS 2's parameter file as the node's config source: a parameter named after an option is that
// option (depth_image), any other is an engine config key (stop.max_iterations), both from one
// file; the run shows both took effect.
TEST(Ros2EndToEnd, ParametersFileSetsTheNodesOptionsAndTheEnginesConfig) {
  constexpr std::uint32_t kDomain = 203;  // private to this test
  const std::string dir = tmpDir("params");
  const std::string params = dir + "/params.yaml";
  std::ofstream(params) << "/**:\n  ros__parameters:\n    depth_image: true\n"
                           "explorer:\n  ros__parameters:\n    stop:\n      max_iterations: 1\n"
                           "other_node:\n  ros__parameters:\n    not_ours: 3\n";
  Observer observer(kDomain);
  Process sim(simArgs(dir, {"--depth-images", "32FC1"}), dir + "/sim.log", kDomain);
  std::vector<std::string> args = nodeArgs(dir + "/ros2");
  for (const char* a : {"--ros-args", "-r", "__node:=explorer", "--params-file"}) args.push_back(a);
  args.push_back(params);
  Process node(args, dir + "/node.log", kDomain);
  std::string why;
  const nlohmann::json s = finishedSummary(dir + "/ros2", node, 120, why);
  ASSERT_TRUE(why.empty()) << why;
  ASSERT_EQ(s.value("status", ""), "ok") << node.tail();
  EXPECT_EQ(s["iterations"].get<int>(), 1) << "stop.max_iterations from the parameter file";
  std::set<std::string> image_readers;
  for (const Endpoint& e : observer.poll())
    if (!std::get<0>(e) && std::get<1>(e).rfind("rt/depth/", 0) == 0) image_readers.insert(std::get<1>(e));
  EXPECT_EQ(image_readers, (std::set<std::string>{"rt/depth/image", "rt/depth/camera_info"})) << "depth_image from the file";
  EXPECT_EQ(node.stop(), 0) << node.tail();
}

// A key the config does not declare is refused by name, with the file (or -p argument) that gave it.
TEST(Ros2EndToEnd, ParameterKeysTheConfigDoesNotDeclareAreRefusedByName) {
  const std::string dir = tmpDir("bad_params");
  const std::string params = dir + "/bad.yaml";
  std::ofstream(params) << "nbv_explorer:\n  ros__parameters:\n    camera:\n      max_rnage_m: 2.0\n";
  std::vector<std::string> args = nodeArgs(dir + "/ros2");
  args.push_back("--ros-args");
  args.push_back("--params-file");
  args.push_back(params);
  {
    Process node(args, dir + "/node.log", 204);
    ASSERT_TRUE(waitUntil(20, [&] { return !node.running(); })) << "the node did not refuse the file in 20 s";
    EXPECT_EQ(node.stop(), 2) << node.tail();
    EXPECT_NE(node.tail().find(params), std::string::npos) << node.tail();
    EXPECT_NE(node.tail().find("max_rnage_m"), std::string::npos) << node.tail();
  }
  std::vector<std::string> p_args = nodeArgs(dir + "/ros2");
  for (const char* a : {"--ros-args", "-p", "sampling.n_candidatez:=5"}) p_args.push_back(a);
  Process node(p_args, dir + "/node_p.log", 204);
  ASSERT_TRUE(waitUntil(20, [&] { return !node.running(); })) << "the node did not refuse -p in 20 s";
  EXPECT_EQ(node.stop(), 2) << node.tail();
  EXPECT_NE(node.tail().find("-p sampling.n_candidatez:=5"), std::string::npos) << node.tail();
  EXPECT_NE(node.tail().find("n_candidatez"), std::string::npos) << node.tail();
}
