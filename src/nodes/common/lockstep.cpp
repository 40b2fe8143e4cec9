#include "common/lockstep.h"

#include <algorithm>
#include <optional>

#include "common/ros_common.h"

namespace dr {

namespace {
void callFront(std::deque<std::function<void()>>& q) {
  auto f = std::move(q.front());
  q.pop_front();
  f();
}
}  // namespace

std::string lockstepTopic(const std::string& node) {
  return "/drone_racing/lockstep/" + (node.rfind('/', 0) == 0 ? node.substr(1) : node);
}

Lockstep::Lockstep(ros::NodeHandle& nh, bool enabled, const std::vector<std::string>& upstream, double timeout,
                   const std::string& self)
    : nh_(nh), enabled_(enabled), timeout_(timeout) {
  self_ = self.empty() ? ros::this_node::getName() : self;
  if (self_.rfind('/', 0) == 0) self_ = self_.substr(1);
  if ("/" + self_ != ros::this_node::getName()) process_ = ros::this_node::getName();
  tick_pub_ = nh_.advertise<drone_racing::LockstepTick>(lockstepTopic(self_), 10000, true);
  upstream_.reserve(upstream.size());
  for (const std::string& n : upstream) {
    upstream_.push_back({n, {}, {}});
    const size_t i = upstream_.size() - 1;
    if (!enabled_) continue;
    upstream_[i].sub = nh_.subscribe<drone_racing::LockstepTick>(
        lockstepTopic(n), 100000, [this, i](const drone_racing::LockstepTick::ConstPtr& m) { onTick(i, m); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  }
  if (enabled_) {
    if (!upstream_.empty()) ready_timer_ = nh_.createWallTimer(ros::WallDuration(0.05), &Lockstep::checkReady, this);
    timeout_timer_ = nh_.createWallTimer(ros::WallDuration(0.05), &Lockstep::checkTimeout, this);
  }
}

bool Lockstep::accept(const std::string& topic, const std::string& publisher) {
  auto it = source_.find(topic);
  bool ok = !process_.empty() && publisher == process_;  // a nodelet of the same manager
  if (it != source_.end())
    ok = ok || publisher == "/" + it->second;
  else
    for (const Upstream& u : upstream_) ok = ok || publisher == "/" + u.name;
  if (!ok) {
    ++forged_;
    DR_WARN_THROTTLE(1.0, "lockstep: %s from %s, not an upstream node of %s: dropped (%lu so far)", topic.c_str(),
                     publisher.c_str(), self_.c_str(), static_cast<unsigned long>(forged_));
  }
  return ok;
}

void Lockstep::onTick(size_t u, const drone_racing::LockstepTick::ConstPtr& m) {
  if (m->ready) return;  // the handshake is sim_bridge's business
  Upstream& up = upstream_[u];
  if (lost_.erase(up.name)) ROS_WARN("lockstep: %s ticks again (t = %.4f s)", up.name.c_str(), m->header.stamp.toSec());
  up.ticks.push_back(m);
  advance();
}

bool Lockstep::complete(const Upstream& u) const {
  std::map<std::string, size_t> need;
  const auto& tick = *u.ticks.front();
  for (uint8_t i : tick.sequence) {
    if (i >= tick.topics.size()) continue;
    const std::string& topic = tick.topics[i];
    if (inputs_.count(topic)) ++need[topic];
  }
  for (const auto& [topic, n] : need) {
    auto q = queues_.find(topic);
    if ((q == queues_.end() ? 0 : q->second.size()) < n) return false;
  }
  return true;
}

void Lockstep::dispatchFront(Upstream& u) {
  const drone_racing::LockstepTick& tick = *u.ticks.front();
  if (dispatch_hook_) dispatch_hook_(tick.header.stamp);
  for (uint8_t i : tick.sequence) {
    if (i >= tick.topics.size()) continue;
    auto q = queues_.find(tick.topics[i]);
    if (q != queues_.end() && !q->second.empty()) callFront(q->second);
  }
  u.ticks.pop_front();
}

void Lockstep::flush(const std::string& node) {
  for (auto& [topic, q] : queues_) {
    auto s = source_.find(topic);
    if (s != source_.end() && s->second != node) continue;
    while (!q.empty()) callFront(q);
  }
}

void Lockstep::advance() {
  if (in_advance_) return;
  in_advance_ = true;
  while (ros::ok()) {
    // Ticks already handled (an upstream that was lost and came back): their messages go in as they are.
    for (Upstream& u : upstream_)
      while (!u.ticks.empty() && last_handled_ >= 0 && u.ticks.front()->header.stamp.toSec() <= last_handled_)
        dispatchFront(u);
    std::optional<ros::Time> earliest;  // the earliest tick waiting
    for (const Upstream& u : upstream_)
      if (!u.ticks.empty() && (!earliest || u.ticks.front()->header.stamp < *earliest))
        earliest = u.ticks.front()->header.stamp;
    if (!earliest) break;
    const ros::Time target = *earliest;
    bool ok = true;
    for (const Upstream& u : upstream_) {
      if (lost_.count(u.name)) continue;
      if (u.ticks.empty() || (u.ticks.front()->header.stamp == target && !complete(u))) ok = false;
    }
    if (!ok) {
      if (!pending_) pending_since_ = ros::WallTime::now();
      pending_ = true;
      break;
    }
    pending_ = false;
    for (Upstream& u : upstream_) {
      if (lost_.count(u.name)) flush(u.name);
      if (!u.ticks.empty() && u.ticks.front()->header.stamp == target) dispatchFront(u);
    }
    last_handled_ = target.toSec();
    if (handler_) handler_(target);
    tickDone(target);
  }
  in_advance_ = false;
}

void Lockstep::tickDone(const ros::Time& t) {
  drone_racing::LockstepTick m;
  m.header.stamp = t;
  m.node = self_;
  m.topics = topics_;
  m.sequence = std::move(sequence_);
  sequence_.clear();
  tick_pub_.publish(m);
}

void Lockstep::checkReady(const ros::WallTimerEvent&) {
  std::string missing;
  for (const ros::Subscriber& s : subs_)
    if (s.getNumPublishers() == 0) missing += " input " + s.getTopic();
  for (const Upstream& u : upstream_)
    if (u.sub.getNumPublishers() == 0) missing += " ticks of " + u.name;
  for (const ros::Publisher& p : pubs_)
    if (p.getNumSubscribers() == 0) missing += " output " + p.getTopic();
  if (!missing.empty()) {
    DR_INFO_THROTTLE(5.0, "lockstep: %s waiting for%s", self_.c_str(), missing.c_str());
    return;
  }
  ready_timer_.stop();
  drone_racing::LockstepTick m;
  m.node = self_;
  m.ready = true;
  m.topics = topics_;
  tick_pub_.publish(m);
}

void Lockstep::checkTimeout(const ros::WallTimerEvent&) {
  if (!pending_ || (ros::WallTime::now() - pending_since_).toSec() < timeout_) return;
  for (const Upstream& u : upstream_) {
    if (lost_.count(u.name)) continue;
    if (u.ticks.empty() || !complete(u)) {
      lost_.insert(u.name);
      ROS_ERROR("lockstep: %s has not finished the tick after t = %.4f s within %.1f s of wall time: %s goes on "
                "without it until it ticks again",
                u.name.c_str(), last_handled_, timeout_, self_.c_str());
    }
  }
  pending_ = false;
  advance();
}

}  // namespace dr
