#include "common/ros_common.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <sched.h>
#include <sys/resource.h>

#include "common/gate_corners.h"

namespace dr {

VehicleState fromMsg(const nav_msgs::Odometry& m) {  // t, p, v, q, w (a unknown: zero)
  return {m.header.stamp.toSec(), toEigen(m.pose.pose.position), toEigen(m.twist.twist.linear),
          toEigen(m.pose.pose.orientation), toEigen(m.twist.twist.angular)};
}

nav_msgs::Odometry toMsg(const VehicleState& s, const std::string& frame, const std::string& child) {
  nav_msgs::Odometry m;
  m.header.stamp = ros::Time(s.t);
  m.header.frame_id = frame;
  m.child_frame_id = child;
  m.pose.pose.position = toPoint(s.p);
  m.pose.pose.orientation = toQuaternion(s.q);
  m.twist.twist.linear = toVector3(s.v);
  m.twist.twist.angular = toVector3(s.w);
  return m;
}

Eigen::Matrix<double, 6, 6> covarianceFromMsg(const boost::array<double, 36>& c) {
  return Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(c.data());
}

void covarianceToMsg(const Eigen::Matrix<double, 6, 6>& m, boost::array<double, 36>* c) {
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(c->data()) = m;
}

visualization_msgs::Marker worldMarker(const std::string& ns, int id, int type, double scale, float r, float g,
                                       float b, float a) {
  visualization_msgs::Marker m;
  m.header.frame_id = "world";
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = scale;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = a;
  return m;
}

void addOutline(const std::array<Eigen::Vector3d, 4>& corners, visualization_msgs::Marker* m) {
  const std::array<int, 4> order = cyclicOrder(corners);
  for (int k = 0; k <= 4; ++k) m->points.push_back(toPoint(corners[order[k % 4]]));
}

FlatReference fromMsg(const drone_racing::FlatReference& m) {
  return {m.header.stamp.toSec(), toEigen(m.position), toEigen(m.velocity), toEigen(m.acceleration), toEigen(m.jerk),
          m.yaw, m.yaw_rate};
}

drone_racing::FlatReference toMsg(const FlatReference& r, const std::string& frame) {
  drone_racing::FlatReference m;
  m.header.stamp = ros::Time(r.t);
  m.header.frame_id = frame;
  m.position = toPoint(r.p);
  m.velocity = toVector3(r.v);
  m.acceleration = toVector3(r.a);
  m.jerk = toVector3(r.j);
  m.yaw = r.yaw;
  m.yaw_rate = r.yaw_rate;
  return m;
}

RateThrustCommand fromMsg(const drone_racing::RateThrust& m) {
  return {m.header.stamp.toSec(), toEigen(m.angular_rates), m.thrust.z};
}

drone_racing::RateThrust toMsg(const RateThrustCommand& c) {
  drone_racing::RateThrust m;
  m.header.stamp = ros::Time(c.t);
  m.header.frame_id = "uav/imu";
  m.angular_rates = toVector3(c.rates);
  m.thrust.z = c.thrust;
  return m;
}

diagnostic_msgs::DiagnosticStatus diagnosticStatus(const std::string& name, uint8_t level, const std::string& message,
                                                   const std::vector<std::pair<std::string, std::string>>& values) {
  diagnostic_msgs::DiagnosticStatus st;
  st.name = name;
  st.hardware_id = "uav";
  st.level = level;
  st.message = message;
  for (const auto& [key, value] : values) {
    st.values.emplace_back();
    st.values.back().key = key;
    st.values.back().value = value;
  }
  return st;
}

drone_racing::PolynomialTrajectory toMsg(const Trajectory& t, uint32_t gate_index, const std::string& frame) {
  drone_racing::PolynomialTrajectory m;
  m.header.stamp = ros::Time(std::max(0.0, t.t0()));
  m.header.frame_id = frame;
  m.order = t.order();
  m.durations = t.durations();
  m.coefficients = t.coefficients();
  m.gate_index = gate_index;
  return m;
}

bool fromMsg(const drone_racing::PolynomialTrajectory& m, Trajectory* out) {
  try {
    *out = Trajectory(m.header.stamp.toSec(), static_cast<int>(m.order), m.durations, m.coefficients);
    return !out->empty();
  } catch (const std::invalid_argument&) {
    return false;
  }
}

nav_msgs::Path toPathMsg(const Trajectory& t, double dt, const ros::Time& stamp) {
  nav_msgs::Path path;
  path.header.stamp = stamp;
  path.header.frame_id = "world";
  for (const FlatReference& r : t.sample(dt, 60.0)) {  // a minute ahead: the hover held after the finish is 1e4 s
    geometry_msgs::PoseStamped& ps = path.poses.emplace_back();
    ps.header = path.header;
    ps.pose.position = toPoint(r.p);
    ps.pose.orientation.z = std::sin(0.5 * r.yaw);
    ps.pose.orientation.w = std::cos(0.5 * r.yaw);
  }
  return path;
}

int decimationParam(ros::NodeHandle& pnh, int fallback) {
  const int d = pnh.param("decimation", fallback);
  if (d < 1 || d > 96) throw ConfigError("~decimation: value " + std::to_string(d) + " outside [1, 96]");
  return d;
}

bool onControlGrid(double t, double dt, int decimation) {
  return decimation <= 1 || !std::isfinite(t) || std::llround(t / dt) % decimation == 0;
}

YamlFile loadConfigParam(ros::NodeHandle& pnh, const std::string& param, ConfigKind kind) {
  std::string path, vehicle;
  if (!pnh.getParam(param, path))
    throw ConfigError(pnh.resolveName(param) + ": required parameter (the path of a YAML file) is not set");
  if ((kind == ConfigKind::Controller || kind == ConfigKind::Estimator) && !pnh.getParam("vehicle", vehicle))
    throw ConfigError(pnh.resolveName("vehicle") + ": required parameter (the path of the vehicle file) is not set");
  return loadConfig(path, kind, vehicle);
}

void runOrDie(const std::string& node, const std::function<void()>& f) {
  // Keeps roscpp up (once started) while f() unwinds: the NodeHandles of an object whose constructor throws
  // are destroyed before the catch, and the last one shuts roscpp (and its console) down with them.
  std::optional<ros::NodeHandle> keep_alive;
  if (ros::isStarted()) keep_alive.emplace();
  try {
    f();
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", node.c_str(), e.what());
    std::fprintf(stderr, "[FATAL] %s: %s\n", node.c_str(), e.what());  // also when rosconsole is gone
    std::fflush(stderr);
    ros::shutdown();
    std::exit(1);
  }
}

namespace {
std::mutex g_constructing;                 // held while a nodelet is constructed
thread_local bool t_constructing = false;  // this thread holds it
}  // namespace

void constructNodelet(const std::string& name, const std::function<void()>& f) {
  runOrDie(name, [&] {
    const std::lock_guard<std::mutex> lock(g_constructing);
    t_constructing = true;
    f();
    t_constructing = false;
  });
}

void applyPriority() {
  const std::string node = ros::this_node::getName();
  int nice = 0, rt = 0;
  ros::param::get("~nice", nice);
  ros::param::get("~realtime_priority", rt);
  if (nice < -20 || nice > 19) throw ConfigError("~nice: value " + std::to_string(nice) + " outside [-20, 19]");
  if (rt < 0 || rt > 99) throw ConfigError("~realtime_priority: value " + std::to_string(rt) + " outside [0, 99]");
  if (nice == 0 && rt == 0) return;
  std::string failed;  // (Linux keeps both per thread: pid 0 is this one)
  if (nice != 0 && setpriority(PRIO_PROCESS, 0, nice) != 0)
    failed = "nice " + std::to_string(nice) + ": " + std::strerror(errno);
  sched_param sp{rt};
  if (rt > 0 && sched_setscheduler(0, SCHED_FIFO, &sp) != 0 && failed.empty())
    failed = "SCHED_FIFO " + std::to_string(rt) + ": " + std::strerror(errno);
  if (!failed.empty())
    ROS_WARN("%s: priority not applied (%s): raising a priority needs root, CAP_SYS_NICE or an RLIMIT_NICE / "
             "RLIMIT_RTPRIO in limits.conf; running at the priority it has", node.c_str(), failed.c_str());
  else
    ROS_INFO("%s: nice %d%s, inherited by every thread it starts", node.c_str(), nice,
             rt > 0 ? (", SCHED_FIFO " + std::to_string(rt)).c_str() : "");
}

void waitForParam(ros::NodeHandle& nh, const std::string& key, double timeout) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(timeout);
  while (!nh.hasParam(key)) {
    if (!ros::ok() || ros::WallTime::now() > give_up)
      throw ConfigError("rosparam " + key + " not set within " + std::to_string(timeout) +
                        " s (is the simulator bridge running?)");
    DR_INFO_THROTTLE(5.0, "%s: waiting for rosparam %s", ros::this_node::getName().c_str(), key.c_str());
    if (t_constructing) g_constructing.unlock();  // (the simulator's nodelet sets it)
    ros::WallDuration(0.05).sleep();
    if (t_constructing) g_constructing.lock();
  }
}

namespace {
double xmlNumber(XmlRpc::XmlRpcValue& e, const std::string& key) {
  if (e.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(e);
  if (e.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(e);
  throw ConfigError("rosparam " + key + ": not a number");
}
std::array<Eigen::Vector3d, 4> gateCornersParam(ros::NodeHandle& nh, const std::string& key) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v) || v.getType() != XmlRpc::XmlRpcValue::TypeArray || v.size() != 4)
    throw ConfigError("rosparam " + key + ": expected [[x,y,z] x4]");
  std::array<Eigen::Vector3d, 4> c;
  for (int k = 0; k < 4; ++k) {
    if (v[k].getType() != XmlRpc::XmlRpcValue::TypeArray || v[k].size() != 3)
      throw ConfigError("rosparam " + key + ": corner " + std::to_string(k) + " is not [x, y, z]");
    for (int i = 0; i < 3; ++i) c[k][i] = xmlNumber(v[k][i], key + " corner " + std::to_string(k));
  }
  const std::string why = checkGateCorners(c);  // the same rules as the course files
  if (!why.empty()) throw ConfigError("rosparam " + key + ": " + why);
  return c;
}
}  // namespace

GateMapParams loadGateMapParams(ros::NodeHandle& nh) {
  waitForParam(nh, "/uav/gate_names");
  GateMapParams g;
  std::vector<std::string> keys;
  nh.getParamNames(keys);
  std::sort(keys.begin(), keys.end());  // by gate name: the batch racer's order (a std::map's)
  const std::string tail = "/nominal_location";
  for (const std::string& k : keys) {
    if (k.rfind("/uav/", 0) != 0 || k.size() <= tail.size() + 5 || k.compare(k.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const std::string name = k.substr(5, k.size() - tail.size() - 5);
    if (name.find('/') != std::string::npos) continue;
    g.names.push_back(name);
    g.corners.push_back(gateCornersParam(nh, k));
    Eigen::Vector4d& b = g.bounds.emplace_back(Eigen::Vector4d::Zero());
    const std::string bkey = "/uav/" + name + "/perturbation_bound";
    XmlRpc::XmlRpcValue v;
    if (nh.getParam(bkey, v)) {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeArray || (v.size() != 3 && v.size() != 5))
        throw ConfigError("rosparam " + bkey + ": expected [dx, dy, yaw_deg] or [dx, dy, yaw_deg, dz, tilt_deg]");
      b << xmlNumber(v[0], bkey), xmlNumber(v[1], bkey), v.size() == 5 ? xmlNumber(v[3], bkey) : 0.0,
          xmlNumber(v[2], bkey) * M_PI / 180.0;
      if (!b.allFinite() || (b.array() < 0).any()) throw ConfigError("rosparam " + bkey + ": bounds must be >= 0");
    }
  }
  if (g.names.empty()) throw ConfigError("no rosparam /uav/<gate>/nominal_location: the gate map is empty");
  loadStartPose(nh, &g.start_p, &g.start_q);
  return g;
}

void loadStartPose(ros::NodeHandle& nh, Eigen::Vector3d* start_p, Eigen::Quaterniond* start_q) {
  const std::string pkey = kStartPoseParam;
  waitForParam(nh, pkey);
  XmlRpc::XmlRpcValue p;
  if (!nh.getParam(pkey, p) || p.getType() != XmlRpc::XmlRpcValue::TypeArray || p.size() != 7)
    throw ConfigError("rosparam " + pkey + ": expected [x, y, z, qx, qy, qz, qw]");
  *start_p << xmlNumber(p[0], pkey), xmlNumber(p[1], pkey), xmlNumber(p[2], pkey);
  *start_q = Eigen::Quaterniond(xmlNumber(p[6], pkey), xmlNumber(p[3], pkey), xmlNumber(p[4], pkey), xmlNumber(p[5], pkey));
  if (!start_p->allFinite() || !(start_q->norm() > 0.5 && start_q->norm() < 2.0))
    throw ConfigError("rosparam " + pkey + ": not a finite position and unit quaternion");
  start_q->normalize();
}

std::vector<MarkerPixel> markersFromMsg(const drone_racing::IRMarkerArray& m) {
  std::vector<MarkerPixel> markers;
  markers.reserve(m.markers.size());
  for (const auto& k : m.markers) {
    MarkerPixel& p = markers.emplace_back(MarkerPixel{k.landmarkID.data, 0, Eigen::Vector2d(k.x, k.y)});
    try {
      p.id = std::stoi(k.markerID.data);
    } catch (const std::exception&) {  // not a number: id 0
    }
  }
  return markers;
}

RaceGateParams loadRaceGateParams(ros::NodeHandle& nh) {
  RaceGateParams g;
  waitForParam(nh, "/uav/gate_names");
  if (!nh.getParam("/uav/gate_names", g.names) || g.names.empty())
    throw ConfigError("rosparam /uav/gate_names is not a non-empty list of gate names");
  for (const std::string& name : g.names) g.corners.push_back(gateCornersParam(nh, "/uav/" + name + "/nominal_location"));
  return g;
}

void DropCounter::drop(const std::string& why) {
  ++count;
  DR_WARN_THROTTLE(1.0, "dropped %s (%lu so far): %s", what.c_str(), static_cast<unsigned long>(count),
                    why.c_str());
}

}  // namespace dr
