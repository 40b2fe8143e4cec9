// Latency probe: measures, on the steady wall clock, how long the racing nodes take to answer
// their inputs, as seen by one passive subscriber of both ends: from a gate update to the published long
// trajectory, and from a state to the published reference (docs/latency.md).
//   in:  /uav/camera/left/ir_beacons, /drone_racing/gate_estimates, /drone_racing/long_horizon/trajectory,
//        /drone_racing/odometry, /drone_racing/reference, /uav/input/rateThrust, /drone_racing/race_status
//   params: ~out (YAML file for the figures; empty: print only),
//           ~tcp_nodelay (default true; false subscribes like a node without tcpNoDelay(), to see
//           what Nagle's algorithm on the publisher's side costs that link),
//           ~raw (optional CSV of every arrival: topic,stamp_ns,wall_ns (steady), for offline analysis)
// Figures (microseconds, count / median / p90 / p99 / max):
//   gate_to_trajectory: gate estimate arrival -> first long trajectory arriving after it whose
//                       header stamp (its t0) is >= the gate message's stamp
//   gate_to_next_trajectory: gate estimate arrival -> first long trajectory arriving after it (any stamp)
//   odometry_to_reference: odometry arrival -> reference with the same stamp (short-horizon planner)
//   odometry_to_command: odometry arrival -> rateThrust with the same stamp (planner + controller)
//   reference_to_command: reference arrival -> rateThrust with the same stamp (controller)
//   beacons_to_gate_estimate: ir_beacons arrival -> gate estimates with the same stamp (perception)
//   clock_lag_at_odometry (sim us): odometry stamp - ros::Time::now() when it arrives, i.e. how far
//                       this node's /clock (roscpp's own subscription, as in every node) trails the state
// The probe's own hop and callback-queue wait (arrivals are stamped in the callbacks, AsyncSpinner) are in both
// ends of every pair, so each difference is the node's processing plus one hop (its publish -> the next
// subscriber). Not cancelled: a publisher writes its subscribers one after another, so the probe's place in
// that order (per run) biases a pair by up to a few hundred us; the `negative` counts show it. Run the probe at
// real-time priority (latency.launch probe_prefix:="chrt -f 10"). Steady clock: ros::SteadyTime.
// Results are printed and written when the race status says finished, or else at shutdown.
#include <drone_racing/GateEstimateArray.h>
#include <drone_racing/IRMarkerArray.h>
#include <drone_racing/PolynomialTrajectory.h>
#include <drone_racing/RaceStatus.h>
#include <drone_racing/RateThrust.h>
#include <drone_racing/FlatReference.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace dr {

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

int64_t nowNs() { return static_cast<int64_t>(ros::SteadyTime::now().toNSec()); }

struct Stats {
  size_t count = 0, negative = 0;  // negative: the `to` message reached the probe first
  double median = 0, p90 = 0, p99 = 0, max = 0, min = 0;
};

// Nearest-rank percentiles of values in microseconds.
Stats stats(std::vector<double> v) {
  if (v.empty()) return {};
  const auto negative = static_cast<size_t>(std::count_if(v.begin(), v.end(), [](double x) { return x < 0.0; }));
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) { return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))]; };
  return {v.size(), negative, rank(0.5), rank(0.9), rank(0.99), v.back(), v.front()};
}

}  // namespace

class LatencyProbe {
 public:
  LatencyProbe(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    out_ = pnh.param<std::string>("out", "");
    raw_ = pnh.param<std::string>("raw", "");
    const auto hints = ros::TransportHints().tcpNoDelay(pnh.param("tcp_nodelay", true));
    subs_.push_back(nh.subscribe("/uav/camera/left/ir_beacons", 100, &LatencyProbe::onBeacons, this, hints));
    subs_.push_back(nh.subscribe("/drone_racing/gate_estimates", 100, &LatencyProbe::onGates, this, hints));
    subs_.push_back(nh.subscribe("/drone_racing/long_horizon/trajectory", 100, &LatencyProbe::onTrajectory, this, hints));
    subs_.push_back(nh.subscribe("/drone_racing/odometry", 1000, &LatencyProbe::onOdometry, this, hints));
    subs_.push_back(nh.subscribe("/drone_racing/reference", 1000, &LatencyProbe::onReference, this, hints));
    subs_.push_back(nh.subscribe("/uav/input/rateThrust", 1000, &LatencyProbe::onCommand, this, hints));
    subs_.push_back(nh.subscribe("/drone_racing/race_status", 10, &LatencyProbe::onStatus, this, hints));
  }

  bool finished() const { return finished_; }

  // Computes, prints and (with ~out) writes the figures; once.
  void report() {
    std::lock_guard<std::mutex> lock(mu_);
    if (reported_) return;
    reported_ = true;
    std::vector<std::pair<std::string, Stats>> rows;
    size_t gate_unmatched = 0, gate_stamp_behind = 0;
    // (a) each gate message -> the trajectory answering it. Arrivals are in callback order.
    std::vector<double> strict, next;
    size_t j = 0;  // first trajectory arriving after the current gate message
    for (const Event& g : gates_) {
      while (j < trajectories_.size() && trajectories_[j].wall_ns < g.wall_ns) ++j;
      if (j == trajectories_.size()) {
        ++gate_unmatched;
        continue;
      }
      next.push_back((trajectories_[j].wall_ns - g.wall_ns) * 1e-3);
      if (trajectories_[j].stamp_ns < g.stamp_ns) ++gate_stamp_behind;
      size_t k = j;
      while (k < trajectories_.size() && trajectories_[k].stamp_ns < g.stamp_ns) ++k;
      if (k < trajectories_.size()) strict.push_back((trajectories_[k].wall_ns - g.wall_ns) * 1e-3);
    }
    rows.emplace_back("gate_to_trajectory", stats(strict));
    rows.emplace_back("gate_to_next_trajectory", stats(next));
    size_t ref_unmatched = 0, cmd_unmatched = 0, cmd_no_ref = 0, gate_no_beacons = 0;
    rows.emplace_back("odometry_to_reference", pairs(odometry_, references_, &ref_unmatched));
    rows.emplace_back("odometry_to_command", pairs(odometry_, commands_, &cmd_unmatched));
    rows.emplace_back("reference_to_command", pairs(references_, commands_, &cmd_no_ref));
    std::unordered_map<int64_t, int64_t> gate_by_stamp;
    for (const Event& g : gates_) gate_by_stamp.emplace(g.stamp_ns, g.wall_ns);
    rows.emplace_back("beacons_to_gate_estimate", pairs(beacons_, gate_by_stamp, &gate_no_beacons));
    rows.emplace_back("clock_lag_at_odometry_sim", stats(clock_lag_));

    std::ostringstream y;
    y << "# latency_probe_node: arrival-to-arrival latencies on the steady wall clock, microseconds\n"
      << "# (node processing + one hop; the probe's own subscription latency cancels)\n";
    y << "messages: {ir_beacons: " << n_beacons_ << ", gate_estimates: " << gates_.size()
      << ", long_trajectories: " << trajectories_.size() << ", odometry: " << odometry_.size()
      << ", references: " << references_.size() << ", commands: " << commands_.size() << "}\n";
    y << "unmatched: {gates_without_later_trajectory: " << gate_unmatched
      << ", gates_whose_next_trajectory_stamp_is_older: " << gate_stamp_behind
      << ", references_without_odometry: " << ref_unmatched << ", commands_without_odometry: " << cmd_unmatched
      << ", commands_without_reference: " << cmd_no_ref << ", gate_estimates_without_beacons: " << gate_no_beacons
      << "}\n";
    y << "race_finished: " << (finished_ ? "true" : "false") << "\n";
    for (const auto& [name, s] : rows)
      y << name << ": {count: " << s.count << ", median_us: " << s.median << ", p90_us: " << s.p90
        << ", p99_us: " << s.p99 << ", max_us: " << s.max << ", min_us: " << s.min
        << ", negative: " << s.negative << "}\n";
    std::printf("latency_probe (us)               count    median       p90       p99       max\n");
    for (const auto& [name, s] : rows)
      std::printf("%-28s %9zu %9.1f %9.1f %9.1f %9.1f\n", name.c_str(), s.count, s.median, s.p90, s.p99, s.max);
    std::printf("%s", y.str().c_str());
    std::fflush(stdout);
    if (!raw_.empty()) writeRaw();
    if (!out_.empty()) {
      std::ofstream f(out_);
      f << y.str();
      if (!f) std::fprintf(stderr, "latency_probe_node: cannot write ~out %s\n", out_.c_str());
    }
  }

 private:
  void writeRaw() const {
    std::ofstream f(raw_);
    f << "topic,stamp_ns,wall_ns\n";
    for (const Event& e : gates_) f << "gate_estimates," << e.stamp_ns << "," << e.wall_ns << "\n";
    for (const Event& e : trajectories_) f << "trajectory," << e.stamp_ns << "," << e.wall_ns << "\n";
    const std::pair<const char*, const ByStamp*> maps[] = {
        {"ir_beacons", &beacons_}, {"odometry", &odometry_}, {"reference", &references_}, {"command", &commands_}};
    for (const auto& m : maps)
      for (const auto& e : *m.second) f << m.first << "," << e.first << "," << e.second << "\n";
    if (!f) std::fprintf(stderr, "latency_probe_node: cannot write ~raw %s\n", raw_.c_str());
  }

  struct Event {
    int64_t stamp_ns, wall_ns;
  };
  using ByStamp = std::unordered_map<int64_t, int64_t>;  // header stamp -> first arrival

  // For every `to` message, the arrival difference to the `from` message of the same stamp.
  static Stats pairs(const ByStamp& from, const ByStamp& to, size_t* unmatched) {
    std::vector<double> d;
    d.reserve(to.size());
    for (const auto& e : to) {
      auto it = from.find(e.first);
      if (it == from.end()) {
        ++*unmatched;
        continue;
      }
      d.push_back((e.second - it->second) * 1e-3);
    }
    return stats(d);
  }

  // An arrival at `wall` of a message stamped `stamp`, into a ByStamp (its first arrival kept) or a vector of Events.
  template <class C>
  void record(C* c, const ros::Time& stamp, int64_t wall) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!reported_) c->insert(c->end(), {static_cast<int64_t>(stamp.toNSec()), wall});
  }

  void onBeacons(const drone_racing::IRMarkerArray& m) {
    record(&beacons_, m.header.stamp, nowNs());
    ++n_beacons_;
  }
  void onGates(const drone_racing::GateEstimateArray& m) { record(&gates_, m.header.stamp, nowNs()); }
  void onTrajectory(const drone_racing::PolynomialTrajectory& m) { record(&trajectories_, m.header.stamp, nowNs()); }
  void onOdometry(const nav_msgs::Odometry& m) {
    const int64_t w = nowNs();
    const ros::Time sim_now = ros::Time::now();
    record(&odometry_, m.header.stamp, w);
    std::lock_guard<std::mutex> lock(mu_);
    if (!reported_ && !sim_now.isZero()) clock_lag_.push_back((m.header.stamp - sim_now).toSec() * 1e6);
  }
  void onReference(const drone_racing::FlatReference& m) { record(&references_, m.header.stamp, nowNs()); }
  void onCommand(const drone_racing::RateThrust& m) { record(&commands_, m.header.stamp, nowNs()); }
  void onStatus(const drone_racing::RaceStatus& m) { if (m.finished) finished_ = true; }

  std::string out_, raw_;
  std::vector<ros::Subscriber> subs_;
  std::mutex mu_;
  bool reported_ = false;
  std::atomic<bool> finished_{false};
  std::atomic<size_t> n_beacons_{0};
  std::vector<Event> gates_, trajectories_;  // in arrival order
  std::vector<double> clock_lag_;            // sim us
  ByStamp beacons_, odometry_, references_, commands_;
};

}  // namespace dr

int main(int argc, char** argv) {
  ros::init(argc, argv, "latency_probe", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, dr::onSignal);
  std::signal(SIGTERM, dr::onSignal);
  ros::NodeHandle nh, pnh("~");
  dr::LatencyProbe probe(nh, pnh);
  // Several threads, so a burst on one topic does not delay the arrival stamps of another.
  ros::AsyncSpinner spinner(4);
  spinner.start();
  while (!dr::g_stop && ros::ok() && !probe.finished()) ros::WallDuration(0.01).sleep();
  if (probe.finished()) ros::WallDuration(0.2).sleep();  // let the last commands in
  probe.report();
  spinner.stop();
  ros::shutdown();
  return 0;
}
