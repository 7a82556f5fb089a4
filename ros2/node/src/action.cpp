#include "nbv/ros2/action.hpp"

#include <algorithm>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace nbv::ros2 {

ActionNames actionNames(const std::string& a) {
  ddsTopicName(a);  // the same rules as a topic name: throws for a bad one
  return {a + "/_action/send_goal", a + "/_action/get_result", a + "/_action/cancel_goal", a + "/_action/feedback",
          a + "/_action/status"};
}

bool isTerminal(GoalStatus s) {
  return s == GoalStatus::Succeeded || s == GoalStatus::Canceled || s == GoalStatus::Aborted;
}

const char* toString(GoalStatus s) {
  switch (s) {
    case GoalStatus::Unknown: return "unknown";
    case GoalStatus::Accepted: return "accepted";
    case GoalStatus::Executing: return "executing";
    case GoalStatus::Canceling: return "canceling";
    case GoalStatus::Succeeded: return "succeeded";
    case GoalStatus::Canceled: return "canceled";
    case GoalStatus::Aborted: return "aborted";
  }
  return "invalid";
}

namespace {
std::mt19937_64& rng() {
  thread_local std::mt19937_64 g{std::random_device{}()};
  return g;
}
}  // namespace

GoalId newGoalId() {
  GoalId id;
  for (auto& b : id) b = static_cast<std::uint8_t>(rng()());
  id[6] = static_cast<std::uint8_t>((id[6] & 0x0f) | 0x40);  // version 4
  id[8] = static_cast<std::uint8_t>((id[8] & 0x3f) | 0x80);  // RFC 4122 variant
  return id;
}

std::uint64_t randomClientGuid() { return rng()(); }

GoalId goalId(const unique_identifier_msgs_msg_dds__UUID_& uuid) {
  GoalId id;
  std::copy(std::begin(uuid.uuid_), std::end(uuid.uuid_), id.begin());
  return id;
}

unique_identifier_msgs_msg_dds__UUID_ toUuid(const GoalId& id) {
  unique_identifier_msgs_msg_dds__UUID_ u{};
  std::copy(id.begin(), id.end(), std::begin(u.uuid_));
  return u;
}

std::string toString(const GoalId& id) {
  std::string s;
  char buf[3];
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) s += '-';
    std::snprintf(buf, sizeof buf, "%02x", id[i]);
    s += buf;
  }
  return s;
}

void GoalTable::add(const GoalId& id, double stamp) { goals_.push_back({id, stamp, GoalStatus::Accepted}); }

bool GoalTable::has(const GoalId& id) const {
  return std::any_of(goals_.begin(), goals_.end(), [&](const Goal& g) { return g.id == id; });
}

GoalStatus GoalTable::status(const GoalId& id) const {
  for (const Goal& g : goals_)
    if (g.id == id) return g.status;
  return GoalStatus::Unknown;
}

void GoalTable::set(const GoalId& id, GoalStatus s) {
  for (Goal& g : goals_) {
    if (g.id != id) continue;
    // rcl_action's goal state machine: no way out of a terminal state, none back to Accepted.
    const bool ok = !isTerminal(g.status) && s != GoalStatus::Accepted && s != GoalStatus::Unknown &&
                    !(g.status == GoalStatus::Canceling && s == GoalStatus::Executing) &&
                    !(s == GoalStatus::Canceled && g.status != GoalStatus::Canceling);
    if (!ok)
      throw std::logic_error(std::string("goal ") + toString(id) + ": no transition from " + toString(g.status) +
                             " to " + toString(s));
    g.status = s;
    return;
  }
  throw std::logic_error("goal " + toString(id) + ": unknown");
}

CancelCode GoalTable::cancel(const GoalId& id, double stamp, std::vector<std::pair<GoalId, double>>& canceling) {
  const bool any_id = std::all_of(id.begin(), id.end(), [](std::uint8_t b) { return b == 0; });
  const bool one = !any_id;
  if (one && !has(id)) return CancelCode::UnknownGoalId;
  bool named_terminal = false;
  for (Goal& g : goals_) {
    const bool named = (one && g.id == id) || (any_id && stamp == 0) || (stamp != 0 && g.stamp <= stamp);
    if (!named) continue;
    if (isTerminal(g.status)) {
      named_terminal = named_terminal || (one && g.id == id);
      continue;
    }
    if (g.status != GoalStatus::Canceling) g.status = GoalStatus::Canceling;
    canceling.emplace_back(g.id, g.stamp);
  }
  if (!canceling.empty()) return CancelCode::None;
  return named_terminal ? CancelCode::GoalTerminated : CancelCode::Rejected;
}

std::unique_ptr<Outgoing<action_msgs_msg_dds__GoalStatusArray_>> GoalTable::statusArray() const {
  auto out = std::make_unique<Outgoing<action_msgs_msg_dds__GoalStatusArray_>>();
  std::vector<action_msgs_msg_dds__GoalStatus_> list;
  for (const Goal& g : goals_) list.push_back({{toUuid(g.id), toStamp(g.stamp)}, static_cast<std::uint8_t>(g.status)});
  fill(out->msg.status_list_, out->storage, std::move(list));
  return out;
}

const RpcType& cancelGoalRequestType() {
  static const RpcType t(nbv_rpc_action_msgs_srv_CancelGoal_Request__desc, action_msgs_srv_dds__CancelGoal_Request__desc);
  return t;
}

const RpcType& cancelGoalResponseType() {
  static const RpcType t(nbv_rpc_action_msgs_srv_CancelGoal_Response__desc, action_msgs_srv_dds__CancelGoal_Response__desc);
  return t;
}

}  // namespace nbv::ros2
