// Readers and writers on a Participant: what rclcpp's subscriptions and publishers are to a node.
// Subscriptions runs one thread that waits on every reader (a Cyclone waitset) and hands each
// sample, while Cyclone lends it, to its callback: the node's executor. Callbacks run on that
// thread only, one at a time.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "nbv/ros2/graph.hpp"
#include "nbv/ros2/messages.hpp"

namespace nbv::ros2 {

// The spec of `ros_name` in `topics`, with its direction turned when `reverse` (the simulator
// speaks the node's topics from the other side). std::invalid_argument naming the topic if absent.
TopicSpec topicSpec(const std::vector<TopicSpec>& topics, const std::string& ros_name, bool reverse = false);

class Subscriptions {
 public:
  explicit Subscriptions(Participant& participant);
  ~Subscriptions();
  Subscriptions(const Subscriptions&) = delete;
  Subscriptions& operator=(const Subscriptions&) = delete;

  // A reader on spec's topic; cb is called with each valid sample (a pointer to the generated C
  // type of spec.type). Add every reader before start().
  void add(const TopicSpec& spec, std::function<void(const void*)> cb);
  // A reader the caller created (a service's request reader).
  void add(dds_entity_t reader, std::function<void(const void*)> cb);
  template <class T>
  void add(const TopicSpec& spec, std::function<void(const T&)> cb) {
    add(spec, [cb = std::move(cb)](const void* s) { cb(*static_cast<const T*>(s)); });
  }
  void start();
  void stop();

 private:
  void loop();
  Participant& participant_;
  dds_entity_t waitset_ = 0, guard_ = 0;
  struct Reader {
    dds_entity_t reader;
    std::function<void(const void*)> cb;
  };
  std::vector<Reader> readers_;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

// A writer on spec's topic. write() throws std::runtime_error naming the topic when Cyclone refuses.
class Writer {
 public:
  Writer(Participant& participant, const TopicSpec& spec);
  void write(const void* sample) const;
  dds_entity_t handle() const { return writer_; }
  // Waits up to timeout_s until at least `n` readers are matched; false on time-out.
  bool waitForReaders(std::size_t n, double timeout_s) const;

 private:
  std::string name_;
  dds_entity_t writer_;
};

// A service's request or reply on the wire as rmw_cyclonedds frames it (its serdata.hpp:
// cdds_request_header_t { uint64_t guid; int64_t seq; } before the message): the wrapper type
// generate.py makes (nbv_rpc::PKG::srv::Name_Request_), registered under the ROS type's own DDS
// name (PKG::srv::dds_::Name_Request_) and without XTypes type information, as rmw_cyclonedds
// registers its types, so that Cyclone matches the two by type name.
class RpcType {
 public:
  RpcType(const dds_topic_descriptor_t& wire, const dds_topic_descriptor_t& ros);
  const dds_topic_descriptor_t* get() const { return &desc_; }

 private:
  dds_topic_descriptor_t desc_;
};

// A service server: requests on rq/<name>Request, replies on rr/<name>Reply with the request's
// guid and sequence number (how an rmw_cyclonedds client finds its reply), reliable (rmw's
// services profile). Request and Response are the generated wrapper types; the handler fills the
// response's ROS message, its strings and sequences in `storage`. Runs on Subscriptions' thread.
template <class Request, class Response>
class ServiceServer {
 public:
  using Handler = std::function<void(const Request&, Response&, SampleStorage&)>;
  ServiceServer(Participant& p, Subscriptions& subs, const std::string& ros_service, const RpcType& request,
                const RpcType& reply, Handler handler)
      : reply_(p.endpoint(ddsServiceTopics(p.names().resolve(ros_service)).reply, reply.get(), QosProfile::Reliable,
                          Direction::Publish)) {
    const dds_entity_t reader = p.endpoint(ddsServiceTopics(p.names().resolve(ros_service)).request, request.get(),
                                           QosProfile::Reliable, Direction::Subscribe);
    // The callback outlives this object in `subs`: it holds the writer's handle, not `this`.
    subs.add(reader, [reply = reply_, handler = std::move(handler)](const void* sample) {
      const auto& req = *static_cast<const Request*>(sample);
      Outgoing<Response> out;
      out.msg.guid = req.guid;
      out.msg.seq = req.seq;
      handler(req, out.msg, out.storage);
      dds_write(reply, &out.msg);
    });
  }

 private:
  dds_entity_t reply_;
};

}  // namespace nbv::ros2
