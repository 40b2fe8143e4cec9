// ROS glue shared by all nodes: message <-> core type conversions and the one
// way a node loads its configuration (fail loudly, never silently default).
#pragma once
#include <diagnostic_msgs/DiagnosticStatus.h>
#include <drone_racing/FlatReference.h>
#include <drone_racing/IRMarkerArray.h>
#include <drone_racing/PolynomialTrajectory.h>
#include <drone_racing/RateThrust.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <visualization_msgs/Marker.h>

#include <array>
#include <atomic>
#include <functional>
#include <vector>
#include <string>

#include "common/config.h"
#include "common/types.h"
#include "race/config_files.h"
#include "common/camera.h"
#include "planning/trajectory.h"

// Throttled logging on wall time: ROS_*_THROTTLE use ros::Time, which is the simulator's /clock in
// a race (it stands still while a node waits for it, so "waiting for ..." would never print).
// The first call prints at once. One clock per call site, shared by the nodelets of a manager (atomic:
// their threads call it at once).
#define DR_LOG_THROTTLE(level, period, ...)                                      \
  do {                                                                           \
    static std::atomic<double> dr_last_log_{-1e18};                              \
    const double dr_now_ = ::ros::WallTime::now().toSec();                       \
    if (dr_now_ - dr_last_log_ >= (period)) {                                    \
      dr_last_log_ = dr_now_;                                                    \
      ROS_LOG(level, ROSCONSOLE_DEFAULT_NAME, __VA_ARGS__);                      \
    }                                                                            \
  } while (0)
#define DR_INFO_THROTTLE(period, ...) DR_LOG_THROTTLE(::ros::console::levels::Info, period, __VA_ARGS__)
#define DR_WARN_THROTTLE(period, ...) DR_LOG_THROTTLE(::ros::console::levels::Warn, period, __VA_ARGS__)
#define DR_ERROR_THROTTLE(period, ...) DR_LOG_THROTTLE(::ros::console::levels::Error, period, __VA_ARGS__)

namespace dr {

// Odometry (pose in world, twist: linear in world, angular in body, as the
// estimator publishes it; child_frame_id uav/imu).
VehicleState fromMsg(const nav_msgs::Odometry& m);
nav_msgs::Odometry toMsg(const VehicleState& s, const std::string& frame = "world",
                         const std::string& child = "uav/imu");

FlatReference fromMsg(const drone_racing::FlatReference& m);
drone_racing::FlatReference toMsg(const FlatReference& r, const std::string& frame = "world");

inline geometry_msgs::Point toPoint(const Eigen::Vector3d& v) { return tf2::toMsg(v); }
inline geometry_msgs::Quaternion toQuaternion(const Eigen::Quaterniond& q) { return tf2::toMsg(q); }
inline geometry_msgs::Vector3 toVector3(const Eigen::Vector3d& v) {
  geometry_msgs::Vector3 m;
  return tf2::toMsg(v, m);
}
// A geometry_msgs Point or Vector3 as Eigen, and a Quaternion.
template <class V>
Eigen::Vector3d toEigen(const V& v) {
  return {v.x, v.y, v.z};
}
inline Eigen::Quaterniond toEigen(const geometry_msgs::Quaternion& q) { return {q.w, q.x, q.y, q.z}; }
// A message's row-major 6x6 covariance (pose: x y z, rotation about x y z) as Eigen, and back.
Eigen::Matrix<double, 6, 6> covarianceFromMsg(const boost::array<double, 36>& c);
void covarianceToMsg(const Eigen::Matrix<double, 6, 6>& m, boost::array<double, 36>* c);

// A marker in the world frame (identity pose, scale `scale` on each axis, colour r g b a), for rviz.
visualization_msgs::Marker worldMarker(const std::string& ns, int id, int type, double scale, float r, float g,
                                       float b, float a);
// A gate's outline as a LINE_STRIP's points: its corners in cyclic order (common/gate_corners.h), closed.
void addOutline(const std::array<Eigen::Vector3d, 4>& corners, visualization_msgs::Marker* m);

RateThrustCommand fromMsg(const drone_racing::RateThrust& m);
drone_racing::RateThrust toMsg(const RateThrustCommand& c);

// Trajectory <-> drone_racing/PolynomialTrajectory (same coefficient layout: piece-major, then x, y, z, yaw,
// then c_0..c_order; header.stamp = t0). fromMsg: false (out untouched) on sizes that do not match,
// non-positive durations or non-finite values.
drone_racing::PolynomialTrajectory toMsg(const Trajectory& t, uint32_t gate_index, const std::string& frame = "world");
bool fromMsg(const drone_racing::PolynomialTrajectory& m, Trajectory* out);
// The first 60 s of the trajectory sampled every dt s as a nav_msgs/Path (world frame, yaw as orientation), for rviz.
nav_msgs::Path toPathMsg(const Trajectory& t, double dt, const ros::Time& stamp);

// A /diagnostics status of the drone's (hardware_id uav) with its (key, value) pairs.
diagnostic_msgs::DiagnosticStatus diagnosticStatus(const std::string& name, uint8_t level, const std::string& message,
                                                   const std::vector<std::pair<std::string, std::string>>& values = {});

// ~decimation (default `fallback`): one control tick every decimation-th physics step; ConfigError outside
// [1, 96]. onControlGrid: whether stamp t (s) is on that grid of steps of dt (a non-finite t is).
int decimationParam(ros::NodeHandle& pnh, int fallback);
bool onControlGrid(double t, double dt, int decimation);

// Reads the private parameter `param` (a path to a YAML file) and loads the file strictly as `kind`
// (race/config_files.h; the controller's and the estimator's loaders also read ~vehicle). Throws ConfigError
// naming the parameter, or the file, the key and the value.
YamlFile loadConfigParam(ros::NodeHandle& pnh, const std::string& param, ConfigKind kind);

// Runs `f`; a ConfigError (or any std::exception) is reported with ROS_FATAL and
// the process exits 1. Nodes wrap their construction in this.
void runOrDie(const std::string& node, const std::function<void()>& f);

// Runs a nodelet's construction `f` as runOrDie does, while no other nodelet of this process is constructed:
// roscpp links a subscriber to a publisher of its own process twice (each message then arrives twice) when one
// thread subscribes to a topic while another advertises it. waitForParam lets the others go on while it waits.
void constructNodelet(const std::string& name, const std::function<void()>& f);

// Scheduling of a node's process, from its private parameters `~nice` (int, -20..19, default 0) and
// `~realtime_priority` (int, 0..99, default 0 = the normal scheduler; > 0: SCHED_FIFO at that priority), set on
// the calling thread: call it from main after ros::init, before roscpp starts (no NodeHandle yet), so every
// thread of the process descends from it and inherits it. Raising a priority (nice < 0) or SCHED_FIFO needs
// root, CAP_SYS_NICE or an RLIMIT_NICE / RLIMIT_RTPRIO (limits.conf): without it the node logs one warning and
// runs at the priority it has. A value outside its range refuses to start (ConfigError). Process nodes only.
void applyPriority();

// Waits (wall time, up to timeout s) until the simulator bridge has set the rosparam `key`;
// throws ConfigError naming the key when it does not appear.
void waitForParam(ros::NodeHandle& nh, const std::string& key, double timeout = 30.0);

// The race gates the simulator bridge put on the parameter server, as FlightGoggles did:
// /uav/gate_names (waited for, race order) and each /uav/GateN/nominal_location [[x,y,z] x4].
// Throws ConfigError naming the parameter on a missing, malformed or non-finite value.
struct RaceGateParams {
  std::vector<std::string> names;
  std::vector<std::array<Eigen::Vector3d, 4>> corners;  // nominal, same order as names
};
RaceGateParams loadRaceGateParams(ros::NodeHandle& nh);

// Every gate of the hall the simulator describes (/uav/<name>/nominal_location, perturbation_bound
// [dx m, dy m, yaw deg] with optional [.., dz m, tilt deg]; a gate without a bound is fixed) and the start
// pose (/uav/flightgoggles_uav_dynamics/init_pose [x y z qx qy qz qw]). Gates sorted by name. Waits for
// /uav/gate_names.
struct GateMapParams {
  std::vector<std::string> names;
  std::vector<std::array<Eigen::Vector3d, 4>> corners;
  std::vector<Eigen::Vector4d> bounds;  // |dx|, |dy|, |dz| m, |yaw| rad
  Eigen::Vector3d start_p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond start_q = Eigen::Quaterniond::Identity();
};
GateMapParams loadGateMapParams(ros::NodeHandle& nh);
// The start pose at rest, kStartPoseParam [x, y, z, qx, qy, qz, qw] (waited for); ConfigError if malformed or unset.
constexpr const char* kStartPoseParam = "/uav/flightgoggles_uav_dynamics/init_pose";
void loadStartPose(ros::NodeHandle& nh, Eigen::Vector3d* p, Eigen::Quaterniond* q);

// FlightGoggles' beacon message as the core takes it; a marker id that is not a number becomes 0
// (malformed: the core counts and ignores it).
std::vector<MarkerPixel> markersFromMsg(const drone_racing::IRMarkerArray& m);

// Throttled-warning counter for dropped bad messages.
struct DropCounter {
  std::string what;
  uint64_t count = 0;
  void drop(const std::string& why);
};

}  // namespace dr
