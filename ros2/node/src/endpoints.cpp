#include "nbv/ros2/endpoints.hpp"

#include <chrono>
#include <stdexcept>

namespace nbv::ros2 {

TopicSpec topicSpec(const std::vector<TopicSpec>& topics, const std::string& ros_name, bool reverse) {
  for (TopicSpec t : topics)
    if (t.ros_name == ros_name) {
      if (reverse) t.direction = t.direction == Direction::Publish ? Direction::Subscribe : Direction::Publish;
      return t;
    }
  throw std::invalid_argument("no topic '" + ros_name + "' in the node's topic table");
}

Subscriptions::Subscriptions(Participant& participant) : participant_(participant) {
  waitset_ = dds_create_waitset(participant_.handle());
  guard_ = dds_create_guardcondition(participant_.handle());
  if (waitset_ < 0 || guard_ < 0) throw std::runtime_error("DDS waitset: " + std::string(dds_strretcode(waitset_)));
  dds_waitset_attach(waitset_, guard_, 0);
}

Subscriptions::~Subscriptions() { stop(); }

void Subscriptions::add(const TopicSpec& spec, std::function<void(const void*)> cb) {
  TopicSpec s = spec;
  s.direction = Direction::Subscribe;
  add(participant_.endpoint(s), std::move(cb));
}

void Subscriptions::add(dds_entity_t reader, std::function<void(const void*)> cb) {
  const dds_entity_t cond = dds_create_readcondition(reader, DDS_ANY_STATE);
  dds_waitset_attach(waitset_, cond, static_cast<dds_attach_t>(readers_.size() + 1));
  readers_.push_back({reader, std::move(cb)});
}

void Subscriptions::start() { thread_ = std::thread([this] { loop(); }); }

void Subscriptions::stop() {
  quit_ = true;
  if (guard_ > 0) dds_set_guardcondition(guard_, true);
  if (thread_.joinable()) thread_.join();
}

void Subscriptions::loop() {
  constexpr int kBatch = 16;
  while (!quit_) {
    dds_attach_t triggered[8];
    const dds_return_t n = dds_waitset_wait(waitset_, triggered, 8, DDS_MSECS(200));
    if (quit_) break;
    for (dds_return_t k = 0; k < n; ++k) {
      if (triggered[k] == 0) continue;
      Reader& r = readers_[static_cast<std::size_t>(triggered[k] - 1)];
      void* samples[kBatch] = {nullptr};
      dds_sample_info_t infos[kBatch];
      const dds_return_t got = dds_take(r.reader, samples, infos, kBatch, kBatch);
      for (dds_return_t i = 0; i < got; ++i)
        if (infos[i].valid_data) r.cb(samples[i]);
      if (got > 0) dds_return_loan(r.reader, samples, got);
    }
  }
}

RpcType::RpcType(const dds_topic_descriptor_t& wire, const dds_topic_descriptor_t& ros)
    : desc_{wire.m_size,  wire.m_align, wire.m_flagset & ~std::uint32_t(DDS_TOPIC_XTYPES_METADATA),
            wire.m_nkeys, ros.m_typename, wire.m_keys, wire.m_nops, wire.m_ops, wire.m_meta, {nullptr, 0},
            {nullptr, 0}, wire.restrict_data_representation} {}

Writer::Writer(Participant& participant, const TopicSpec& spec) : name_(spec.ros_name) {
  TopicSpec s = spec;
  s.direction = Direction::Publish;
  writer_ = participant.endpoint(s);
}

void Writer::write(const void* sample) const {
  const dds_return_t rc = dds_write(writer_, sample);
  if (rc < 0) throw std::runtime_error("DDS write on " + name_ + ": " + dds_strretcode(rc));
}

bool Writer::waitForReaders(std::size_t n, double timeout_s) const {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer_, &st) == 0 && st.current_count >= n) return true;
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace nbv::ros2
