// ROS 2 actions on DDS as rcl_action puts them on the wire (rcl_action/names.c, default_qos.h),
// for any action rosidl generated: for action /a,
//   services /a/_action/send_goal   (<Name>_SendGoal: goal_id + goal -> accepted, stamp),
//            /a/_action/get_result  (<Name>_GetResult: goal_id -> status, result; answered when
//                                    the goal has ended, as rcl_action's server defers it),
//            /a/_action/cancel_goal (action_msgs/srv/CancelGoal),
//   topics   /a/_action/feedback    (<Name>_FeedbackMessage: goal_id + feedback; default QoS),
//            /a/_action/status      (action_msgs/msg/GoalStatusArray; reliable, transient local,
//                                    keep last 1).
// One server and one client for every action: an action's types come in through a traits struct
// that NBV_ROS2_ACTION_TRAITS writes from the generated names.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "action_msgs/msg/dds_/GoalStatusArray_.h"
#include "action_msgs/srv/CancelGoal_rpc.h"
#include "nbv/ros2/endpoints.hpp"

namespace nbv::ros2 {

// rcl_action's topic and service names of an action (fully qualified): "/a" -> "/a/_action/...".
struct ActionNames {
  std::string send_goal, get_result, cancel_goal, feedback, status;
};
ActionNames actionNames(const std::string& ros_action);

// action_msgs/msg/GoalStatus's constants.
enum class GoalStatus : std::uint8_t {
  Unknown = 0, Accepted = 1, Executing = 2, Canceling = 3, Succeeded = 4, Canceled = 5, Aborted = 6
};
bool isTerminal(GoalStatus s);
const char* toString(GoalStatus s);
// action_msgs/srv/CancelGoal's return codes.
enum class CancelCode : std::uint8_t { None = 0, Rejected = 1, UnknownGoalId = 2, GoalTerminated = 3 };

using GoalId = std::array<std::uint8_t, 16>;
// A random version-4 UUID (rclcpp_action's generate_goal_id).
GoalId newGoalId();
GoalId goalId(const unique_identifier_msgs_msg_dds__UUID_& uuid);
unique_identifier_msgs_msg_dds__UUID_ toUuid(const GoalId& id);
std::string toString(const GoalId& id);

// The goals of one server and rcl_action's rules for them (rcl_action/goal_state_machine.c and
// action_server.c's cancel request): which goals a CancelGoal request names, and the status array.
// Not thread-safe: the server guards it.
class GoalTable {
 public:
  void add(const GoalId& id, double stamp);
  bool has(const GoalId& id) const;
  GoalStatus status(const GoalId& id) const;  // Unknown for an id never seen
  // Accepted -> Executing -> (Canceling ->) terminal; anything else throws std::logic_error.
  void set(const GoalId& id, GoalStatus s);
  // The goals a cancel request names (zero id and stamp: all; zero id: all accepted at or before
  // stamp; an id: that one, and with a stamp those before it too) that can still be canceled, now
  // Canceling; the code as rcl_action answers it.
  CancelCode cancel(const GoalId& id, double stamp, std::vector<std::pair<GoalId, double>>& canceling);
  std::unique_ptr<Outgoing<action_msgs_msg_dds__GoalStatusArray_>> statusArray() const;

 private:
  struct Goal {
    GoalId id;
    double stamp;
    GoalStatus status;
  };
  std::vector<Goal> goals_;
};

// An action's generated types and descriptors, named the way generate.py and idlc name them.
#define NBV_ROS2_ACTION_TRAITS(Traits, pkg, Name)                                                                   \
  struct Traits {                                                                                                  \
    using Goal = pkg##_action_dds__##Name##_Goal_;                                                                 \
    using Result = pkg##_action_dds__##Name##_Result_;                                                             \
    using Feedback = pkg##_action_dds__##Name##_Feedback_;                                                         \
    using FeedbackMessage = pkg##_action_dds__##Name##_FeedbackMessage_;                                           \
    using SendGoalRequest = nbv_rpc_##pkg##_action_##Name##_SendGoal_Request_;                                     \
    using SendGoalResponse = nbv_rpc_##pkg##_action_##Name##_SendGoal_Response_;                                   \
    using GetResultRequest = nbv_rpc_##pkg##_action_##Name##_GetResult_Request_;                                   \
    using GetResultResponse = nbv_rpc_##pkg##_action_##Name##_GetResult_Response_;                                 \
    static const ::nbv::ros2::RpcType& sendGoalRequest() {                                                                      \
      static const ::nbv::ros2::RpcType t(nbv_rpc_##pkg##_action_##Name##_SendGoal_Request__desc,                               \
                             pkg##_action_dds__##Name##_SendGoal_Request__desc);                                   \
      return t;                                                                                                    \
    }                                                                                                              \
    static const ::nbv::ros2::RpcType& sendGoalResponse() {                                                                     \
      static const ::nbv::ros2::RpcType t(nbv_rpc_##pkg##_action_##Name##_SendGoal_Response__desc,                              \
                             pkg##_action_dds__##Name##_SendGoal_Response__desc);                                  \
      return t;                                                                                                    \
    }                                                                                                              \
    static const ::nbv::ros2::RpcType& getResultRequest() {                                                                     \
      static const ::nbv::ros2::RpcType t(nbv_rpc_##pkg##_action_##Name##_GetResult_Request__desc,                              \
                             pkg##_action_dds__##Name##_GetResult_Request__desc);                                  \
      return t;                                                                                                    \
    }                                                                                                              \
    static const ::nbv::ros2::RpcType& getResultResponse() {                                                                    \
      static const ::nbv::ros2::RpcType t(nbv_rpc_##pkg##_action_##Name##_GetResult_Response__desc,                             \
                             pkg##_action_dds__##Name##_GetResult_Response__desc);                                 \
      return t;                                                                                                    \
    }                                                                                                              \
    static const dds_topic_descriptor_t* feedbackMessage() { return &pkg##_action_dds__##Name##_FeedbackMessage__desc; } \
  }

// CancelGoal's wire types (action_msgs/srv/CancelGoal behind rmw_cyclonedds' request header).
const RpcType& cancelGoalRequestType();
const RpcType& cancelGoalResponseType();

// A server of one action. Requests are handled on `calls`' thread; the goal's owner (any other
// thread) reports progress with setExecuting / publishFeedback / finish. Goals are decided by
// `on_goal` (false = rejected); `on_cancel` hears that a goal's cancel was accepted (it is then
// Canceling; the owner ends it with finish(Canceled) when it has stopped).
template <class A>
class ActionServer {
 public:
  using OnGoal = std::function<bool(const GoalId&, const typename A::Goal&)>;
  using OnCancel = std::function<void(const GoalId&)>;
  ActionServer(Participant& p, Subscriptions& calls, const std::string& ros_action, OnGoal on_goal, OnCancel on_cancel)
      : state_(std::make_shared<State>()) {
    const ActionNames n = actionNames(ros_action);
    State& s = *state_;
    s.feedback = p.endpoint(ddsTopicName(n.feedback), A::feedbackMessage(), QosProfile::Reliable, Direction::Publish);
    s.status = p.endpoint(ddsTopicName(n.status), &action_msgs_msg_dds__GoalStatusArray__desc,
                          QosProfile::TransientLocal, Direction::Publish);
    s.result_reply = p.endpoint(ddsServiceTopics(n.get_result).reply, A::getResultResponse().get(), QosProfile::Reliable,
                                Direction::Publish);
    // The callbacks share the state, not `this`: `calls` may outlive the server object.
    std::shared_ptr<State> state = state_;
    send_goal_ = std::make_unique<ServiceServer<typename A::SendGoalRequest, typename A::SendGoalResponse>>(
        p, calls, n.send_goal, A::sendGoalRequest(), A::sendGoalResponse(),
        [state, on_goal](const typename A::SendGoalRequest& req, typename A::SendGoalResponse& res, SampleStorage&) {
          const GoalId id = goalId(req.request.goal_id_);
          const double stamp = now();
          res.response.stamp_ = toStamp(stamp);
          std::lock_guard<std::mutex> lock(state->mutex);
          res.response.accepted_ = !state->goals.has(id) && on_goal(id, req.request.goal_);
          if (res.response.accepted_) {
            state->goals.add(id, stamp);
            state->publishStatus();
          }
        });
    cancel_ = std::make_unique<ServiceServer<nbv_rpc_action_msgs_srv_CancelGoal_Request_, nbv_rpc_action_msgs_srv_CancelGoal_Response_>>(
        p, calls, n.cancel_goal, cancelGoalRequestType(), cancelGoalResponseType(),
        [state, on_cancel](const nbv_rpc_action_msgs_srv_CancelGoal_Request_& req,
                           nbv_rpc_action_msgs_srv_CancelGoal_Response_& res, SampleStorage& storage) {
          std::vector<std::pair<GoalId, double>> canceling;
          {
            std::lock_guard<std::mutex> lock(state->mutex);
            res.response.return_code_ = static_cast<std::uint8_t>(state->goals.cancel(
                goalId(req.request.goal_info_.goal_id_), seconds(req.request.goal_info_.stamp_), canceling));
            if (!canceling.empty()) state->publishStatus();
          }
          std::vector<action_msgs_msg_dds__GoalInfo_> infos;
          for (const auto& [id, stamp] : canceling) {
            infos.push_back({toUuid(id), toStamp(stamp)});
            on_cancel(id);
          }
          fill(res.response.goals_canceling_, storage, std::move(infos));
        });
    const dds_entity_t results = p.endpoint(ddsServiceTopics(n.get_result).request, A::getResultRequest().get(),
                                            QosProfile::Reliable, Direction::Subscribe);
    calls.add(results, [state](const void* sample) {
      const auto& req = *static_cast<const typename A::GetResultRequest*>(sample);
      std::lock_guard<std::mutex> lock(state->mutex);
      const GoalId id = goalId(req.request.goal_id_);
      if (state->goals.has(id) && !isTerminal(state->goals.status(id))) {
        state->waiting.push_back({id, req.guid, req.seq});
        return;
      }
      state->reply(id, req.guid, req.seq);
    });
  }

  void setExecuting(const GoalId& id) { transition(id, GoalStatus::Executing); }
  GoalStatus status(const GoalId& id) const {
    std::lock_guard<std::mutex> lock(state_->mutex);
    return state_->goals.status(id);
  }
  void publishFeedback(const GoalId& id, const std::function<void(typename A::Feedback&, SampleStorage&)>& fill_in) {
    Outgoing<typename A::FeedbackMessage> out;
    out.msg.goal_id_ = toUuid(id);
    fill_in(out.msg.feedback_, out.storage);
    dds_write(state_->feedback, &out.msg);
  }
  // Ends the goal (status Succeeded, Canceled or Aborted) with its result, which answers every
  // get_result request waiting for it and every later one.
  void finish(const GoalId& id, GoalStatus terminal, const std::function<void(typename A::Result&, SampleStorage&)>& fill_in) {
    auto out = std::make_unique<Outgoing<typename A::GetResultResponse>>();
    out->msg.response.status_ = static_cast<std::uint8_t>(terminal);
    fill_in(out->msg.response.result_, out->storage);
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->goals.set(id, terminal);
    state_->results[id] = std::move(out);
    state_->publishStatus();
    for (auto it = state_->waiting.begin(); it != state_->waiting.end();) {
      if (it->id == id) {
        state_->reply(id, it->guid, it->seq);
        it = state_->waiting.erase(it);
      } else {
        ++it;
      }
    }
  }

 private:
  void transition(const GoalId& id, GoalStatus s) {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->goals.set(id, s);
    state_->publishStatus();
  }
  struct Waiting {
    GoalId id;
    std::uint64_t guid;
    std::int64_t seq;
  };
  struct State {
    mutable std::mutex mutex;
    GoalTable goals;
    dds_entity_t feedback = 0, status = 0, result_reply = 0;
    std::vector<Waiting> waiting;
    std::map<GoalId, std::unique_ptr<Outgoing<typename A::GetResultResponse>>> results;
    void publishStatus() { dds_write(status, &goals.statusArray()->msg); }
    // A get_result reply: the goal's result, or status Unknown and an empty result for a goal the
    // server never accepted (rcl_action answers so too; Cyclone writes a null string as "").
    void reply(const GoalId& id, std::uint64_t guid, std::int64_t seq) {
      auto it = results.find(id);
      if (it == results.end()) {
        Outgoing<typename A::GetResultResponse> none;
        none.msg.guid = guid;
        none.msg.seq = seq;
        dds_write(result_reply, &none.msg);
        return;
      }
      it->second->msg.guid = guid;
      it->second->msg.seq = seq;
      dds_write(result_reply, &it->second->msg);
    }
  };
  std::shared_ptr<State> state_;
  std::unique_ptr<ServiceServer<typename A::SendGoalRequest, typename A::SendGoalResponse>> send_goal_;
  std::unique_ptr<ServiceServer<nbv_rpc_action_msgs_srv_CancelGoal_Request_, nbv_rpc_action_msgs_srv_CancelGoal_Response_>> cancel_;
};

// A client of one action, polled by its caller's thread (no executor of its own): rclcpp_action's
// send_goal, get_result, cancel and the feedback and status topics.
template <class A>
class ActionClient {
 public:
  ActionClient(Participant& p, const std::string& ros_action) : names_(actionNames(ros_action)), guid_(randomGuid()) {
    send_goal_ = p.endpoint(ddsServiceTopics(names_.send_goal).request, A::sendGoalRequest().get(), QosProfile::Reliable,
                            Direction::Publish);
    send_goal_reply_ = p.endpoint(ddsServiceTopics(names_.send_goal).reply, A::sendGoalResponse().get(),
                                  QosProfile::Reliable, Direction::Subscribe);
    get_result_ = p.endpoint(ddsServiceTopics(names_.get_result).request, A::getResultRequest().get(),
                             QosProfile::Reliable, Direction::Publish);
    get_result_reply_ = p.endpoint(ddsServiceTopics(names_.get_result).reply, A::getResultResponse().get(),
                                   QosProfile::Reliable, Direction::Subscribe);
    cancel_ = p.endpoint(ddsServiceTopics(names_.cancel_goal).request, cancelGoalRequestType().get(),
                         QosProfile::Reliable, Direction::Publish);
    cancel_reply_ = p.endpoint(ddsServiceTopics(names_.cancel_goal).reply, cancelGoalResponseType().get(),
                               QosProfile::Reliable, Direction::Subscribe);
    feedback_ = p.endpoint(ddsTopicName(names_.feedback), A::feedbackMessage(), QosProfile::Reliable, Direction::Subscribe);
    status_ = p.endpoint(ddsTopicName(names_.status), &action_msgs_msg_dds__GoalStatusArray__desc,
                         QosProfile::TransientLocal, Direction::Subscribe);
  }
  const ActionNames& names() const { return names_; }

  // True once the server's three request readers have matched this client's writers.
  bool serverReady() const { return matched(send_goal_) && matched(get_result_) && matched(cancel_); }
  // Sends a goal; its reply comes through accepted().
  GoalId sendGoal(const typename A::Goal& goal) {
    typename A::SendGoalRequest req{};
    req.guid = guid_;
    req.seq = ++seq_;
    const GoalId id = newGoalId();
    req.request.goal_id_ = toUuid(id);
    req.request.goal_ = goal;
    write(send_goal_, &req, names_.send_goal);
    send_goal_seq_ = req.seq;
    return id;
  }
  // The server's answer to the last sendGoal, once it came (nullopt until then).
  std::optional<bool> accepted() {
    return takeReply<typename A::SendGoalResponse, bool>(send_goal_reply_, send_goal_seq_,
                                                         [](const auto& r) { return r.response.accepted_; });
  }
  void requestResult(const GoalId& id) {
    typename A::GetResultRequest req{};
    req.guid = guid_;
    req.seq = ++seq_;
    req.request.goal_id_ = toUuid(id);
    write(get_result_, &req, names_.get_result);
    result_seq_ = req.seq;
  }
  // The reply to the last requestResult, once it came: read while Cyclone lends it; true when one
  // was read.
  bool takeResult(const std::function<void(const typename A::GetResultResponse&)>& read) {
    return takeReply<typename A::GetResultResponse, bool>(get_result_reply_, result_seq_, [&](const auto& r) {
             read(r);
             return true;
           }).has_value();
  }
  void cancel(const GoalId& id) {
    nbv_rpc_action_msgs_srv_CancelGoal_Request_ req{};
    req.guid = guid_;
    req.seq = ++seq_;
    req.request.goal_info_.goal_id_ = toUuid(id);
    write(cancel_, &req, names_.cancel_goal);
    cancel_seq_ = req.seq;
  }
  std::optional<CancelCode> cancelReply() {
    return takeReply<nbv_rpc_action_msgs_srv_CancelGoal_Response_, CancelCode>(
        cancel_reply_, cancel_seq_, [](const auto& r) { return static_cast<CancelCode>(r.response.return_code_); });
  }
  // Every feedback message of goal `id` that has come since the last call.
  void takeFeedback(const GoalId& id, const std::function<void(const typename A::Feedback&)>& read) {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    int n;
    while ((n = dds_take(feedback_, samples, infos, 16, 16)) > 0) {
      for (int i = 0; i < n; ++i) {
        const auto* m = static_cast<const typename A::FeedbackMessage*>(samples[i]);
        if (infos[i].valid_data && goalId(m->goal_id_) == id) read(m->feedback_);
      }
      dds_return_loan(feedback_, samples, n);
    }
  }
  // The status of `id` in the latest status array (Unknown until one names it).
  GoalStatus status(const GoalId& id) {
    void* samples[1] = {nullptr};
    dds_sample_info_t info;
    const int n = dds_read(status_, samples, &info, 1, 1);
    GoalStatus s = last_status_.count(id) ? last_status_[id] : GoalStatus::Unknown;
    if (n > 0) {
      const auto* a = static_cast<const action_msgs_msg_dds__GoalStatusArray_*>(samples[0]);
      if (info.valid_data)
        for (std::uint32_t k = 0; k < a->status_list_._length; ++k)
          if (goalId(a->status_list_._buffer[k].goal_info_.goal_id_) == id)
            s = last_status_[id] = static_cast<GoalStatus>(a->status_list_._buffer[k].status_);
      dds_return_loan(status_, samples, n);
    }
    return s;
  }

 private:
  static std::uint64_t randomGuid();
  static bool matched(dds_entity_t writer) {
    dds_publication_matched_status_t st;
    return dds_get_publication_matched_status(writer, &st) == 0 && st.current_count > 0;
  }
  static void write(dds_entity_t writer, const void* sample, const std::string& service) {
    if (dds_write(writer, sample) != DDS_RETCODE_OK) throw std::runtime_error("could not call " + service);
  }
  // The reply to this client's request `seq` (rmw_cyclonedds' clients keep those with their own
  // guid; older replies are dropped).
  template <class Reply, class T, class F>
  std::optional<T> takeReply(dds_entity_t reader, std::int64_t seq, const F& get) {
    void* samples[1] = {nullptr};
    dds_sample_info_t info;
    while (dds_take(reader, samples, &info, 1, 1) == 1) {
      const auto* r = static_cast<const Reply*>(samples[0]);
      std::optional<T> out;
      if (info.valid_data && r->guid == guid_ && r->seq == seq) out = get(*r);
      dds_return_loan(reader, samples, 1);
      if (out) return out;
    }
    return std::nullopt;
  }
  ActionNames names_;
  std::uint64_t guid_;
  std::int64_t seq_ = 0, send_goal_seq_ = -1, result_seq_ = -1, cancel_seq_ = -1;
  dds_entity_t send_goal_, send_goal_reply_, get_result_, get_result_reply_, cancel_, cancel_reply_, feedback_, status_;
  std::map<GoalId, GoalStatus> last_status_;
};

std::uint64_t randomClientGuid();
template <class A>
std::uint64_t ActionClient<A>::randomGuid() {
  return randomClientGuid();
}

}  // namespace nbv::ros2
