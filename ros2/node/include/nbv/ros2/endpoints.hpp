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

}  // namespace nbv::ros2
