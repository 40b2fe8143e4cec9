// Lockstep pacing across the node graph (msg/LockstepTick.msg).
//
// In lockstep (sim_bridge ~pacing lockstep, every racing node ~lockstep true) each control tick runs
// through the nodes in order: sim_bridge -> state_estimator -> gate_perception -> long_horizon_planner
// -> short_horizon_planner -> controller -> sim_bridge. A node publishes its lockstep outputs through
// this class, which lists them, in publish order, in the tick it publishes when it has handled the tick.
// A node downstream queues its lockstep inputs and handles tick t only when every upstream node has
// ticked t and each message listed there has arrived; it then hands them over in the upstreams' order
// and, within one upstream, in that node's publish order: the same inputs in the same order on every
// run, whatever the machine load. So a lockstep race is repeatable bit for bit, and it is the race the
// batch racer flies (race/race_stack.cpp makes the same calls in the same order).
//
// Faults: an upstream that has not ticked within `timeout` s of wall time while another has is
// reported (ROS_ERROR, lost()) and no longer waited for, until it ticks again; its queued messages are
// handed over as they come. Messages on a lockstep input from a node that is not an upstream are
// dropped and counted (a forged publisher cannot shift the sequence).
// Start: a node publishes a `ready` tick once its lockstep inputs have publishers and its outputs
// subscribers; sim_bridge starts the race when every node of ~lockstep_nodes is ready.
// In realtime pacing inputs are handed over as they arrive and ticks are heartbeats.
#pragma once
#include <drone_racing/LockstepTick.h>
#include <ros/ros.h>

#include <boost/make_shared.hpp>

#include <deque>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace dr {

// The tick topic of a node: /drone_racing/lockstep/<node> (node name without the leading '/').
std::string lockstepTopic(const std::string& node);

class Lockstep {
 public:
  // upstream: the nodes whose ticks this node waits for, in the order their messages are handed over.
  // self: this node's name ("" = the process's, ros::this_node::getName()); a nodelet gives its own
  // (nodelet::Nodelet::getName()). A nodelet's messages carry the manager's name as their publisher,
  // so a nodelet also accepts lockstep inputs published from its own process (the other nodelets of
  // its manager); a forger in another process is still dropped.
  Lockstep(ros::NodeHandle& nh, bool enabled, const std::vector<std::string>& upstream, double timeout = 1.0,
           const std::string& self = "");
  bool enabled() const { return enabled_; }

  // A lockstep input from `from` (one of the upstream nodes; "" = any of them). The Lockstep keeps the
  // subscription; the one returned is for its queries (getNumPublishers).
  template <class M>
  ros::Subscriber subscribe(const std::string& topic, const std::string& from,
                            const std::function<void(const M&)>& cb, uint32_t queue = 100) {
    const std::string name = ros::names::resolve(topic);
    inputs_.insert(name);
    if (!from.empty()) source_[name] = from;
    boost::function<void(const ros::MessageEvent<M const>&)> f = [this, name, cb](const ros::MessageEvent<M const>& e) {
      if (!enabled_) {
        cb(*e.getMessage());
        return;
      }
      if (!accept(name, e.getPublisherName())) return;
      const boost::shared_ptr<M const> m = e.getMessage();
      queues_[name].push_back([cb, m] { cb(*m); });
      advance();
    };
    return subs_.emplace_back(nh_.subscribe<M>(name, enabled_ ? 100000 : queue, f, ros::VoidConstPtr(),
                                               ros::TransportHints().tcpNoDelay()));
  }

  // The same with obj's member function f as the callback.
  template <class M, class T>
  ros::Subscriber subscribe(const std::string& topic, const std::string& from, void (T::*f)(const M&), T* obj,
                            uint32_t queue = 100) {
    return subscribe<M>(topic, from, [f, obj](const M& m) { (obj->*f)(m); }, queue);
  }

  // A lockstep output; publish with publish(index, msg) so that the tick lists it.
  template <class M>
  int advertise(const std::string& topic, uint32_t queue, bool latch = false) {
    pubs_.push_back(nh_.advertise<M>(topic, enabled_ ? std::max<uint32_t>(queue, 10000) : queue, latch));
    topics_.push_back(ros::names::resolve(topic));
    published_.push_back(0);
    return static_cast<int>(pubs_.size()) - 1;
  }
  // Published as a shared pointer: subscribers in the same process (nodelets) get it without
  // serialisation (roscpp's intra-process path); others as before.
  template <class M>
  void publish(int index, const M& m) {
    pubs_[index].publish(boost::make_shared<M>(m));
    sequence_.push_back(static_cast<uint8_t>(index));
    ++published_[index];
  }
  // Messages published on each output so far: (topic, count), in advertise order.
  std::vector<std::pair<std::string, uint64_t>> publishedCounts() const {
    std::vector<std::pair<std::string, uint64_t>> out;
    for (size_t i = 0; i < topics_.size(); ++i) out.emplace_back(topics_[i], published_[i]);
    return out;
  }

  // Lockstep: called for each control tick once all its inputs were handed over; the tick is then
  // published. Realtime: not called; the node calls tickDone() itself (heartbeat).
  void setTickHandler(const std::function<void(const ros::Time&)>& f) { handler_ = f; }
  // Lockstep: called with a tick's time before the messages it lists are handed over (a recorder stamps them).
  void setDispatchHook(const std::function<void(const ros::Time&)>& f) { dispatch_hook_ = f; }
  void tickDone(const ros::Time& t);

  const std::set<std::string>& lost() const { return lost_; }
  double lastTick() const { return last_handled_; }

 private:
  struct Upstream {
    std::string name;
    std::deque<drone_racing::LockstepTick::ConstPtr> ticks;
    ros::Subscriber sub;
  };
  bool accept(const std::string& topic, const std::string& publisher);
  void onTick(size_t u, const drone_racing::LockstepTick::ConstPtr& m);
  void advance();
  bool complete(const Upstream& u) const;  // every message of its front tick has arrived
  void dispatchFront(Upstream& u);  // hands over the messages its front tick lists, then drops that tick
  void flush(const std::string& node);  // hand over everything queued from a lost node
  void checkReady(const ros::WallTimerEvent&);
  void checkTimeout(const ros::WallTimerEvent&);

  ros::NodeHandle nh_;
  bool enabled_;
  double timeout_;
  std::string self_, process_;  // process_: the process's node name when self_ differs (a nodelet)
  std::vector<Upstream> upstream_;
  std::set<std::string> inputs_;
  std::map<std::string, std::string> source_;  // topic -> the upstream node it must come from
  std::map<std::string, std::deque<std::function<void()>>> queues_;
  std::vector<ros::Subscriber> subs_;
  std::vector<ros::Publisher> pubs_;
  std::vector<std::string> topics_;
  std::vector<uint8_t> sequence_;
  std::vector<uint64_t> published_;
  ros::Publisher tick_pub_;
  std::function<void(const ros::Time&)> handler_, dispatch_hook_;
  std::set<std::string> lost_;
  double last_handled_ = -1.0;
  bool in_advance_ = false;
  uint64_t forged_ = 0;
  ros::WallTime pending_since_;
  bool pending_ = false;
  ros::WallTimer ready_timer_, timeout_timer_;
};

}  // namespace dr
