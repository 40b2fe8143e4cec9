#include "race/race_stack.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "control/limits.h"

namespace dr {

RaceConfig RaceConfig::defaults(const std::string& dir) {
  RaceConfig c;
  c.vehicle = dir + "/vehicle/flightgoggles.yaml";
  c.controller_file = dir + "/controller.yaml";
  c.planner_file = dir + "/profiles/generalist.yaml";  // the race default, as race.launch
  c.perception_file = dir + "/perception.yaml";
  c.estimator_file = dir + "/estimator.yaml";
  return c;
}

namespace {
std::vector<GateCorners> raceCorners(const std::map<std::string, GateCorners>& nominal,
                                     const std::vector<std::string>& race_gates) {
  std::vector<GateCorners> corners;
  for (const auto& n : race_gates) {
    auto it = nominal.find(n);
    if (it == nominal.end()) throw ConfigError("race gate '" + n + "' is not in the nominal gate map");
    corners.push_back(it->second);
  }
  return corners;
}

GatePerception makePerception(const RaceConfig& c, const std::map<std::string, GateCorners>& nominal,
                              const std::vector<std::string>& race) {
  YamlFile vehicle = YamlFile::load(c.vehicle);
  return GatePerception(GatePerceptionParams::fromYaml(YamlFile::load(c.perception_file)),
                        CameraIntrinsics::fromYaml(vehicle.child("camera")), defaultBodyToCamera(), nominal,
                        race);
}
}  // namespace

RaceStack::RaceStack(const RaceConfig& config, const std::map<std::string, GateCorners>& nominal,
                     const std::vector<std::string>& race_gates, const Eigen::Vector3d& start)
    : config_(config),
      planner_params_(PlannerParams::load(config.planner_file)),
      estimator_(StateEstimatorParams::fromYaml(YamlFile::load(config.estimator_file),
                                                YamlFile::load(config.vehicle), config.estimator)),
      perception_(makePerception(config, nominal, race_gates)),
      tracker_(planner_params_, race_gates, raceCorners(nominal, race_gates)),
      short_planner_(planner_params_),
      race_gates_(race_gates),
      nominal_(nominal) {
  YamlFile vehicle = YamlFile::load(config.vehicle);
  YamlFile ctrl = YamlFile::load(config.controller_file);
  ControlLimits limits = ControlLimits::fromYaml(vehicle, ctrl);
  controller_ = makeController(config.controller, ctrl, limits);
  VehicleState s0;
  s0.p = start;
  tracker_.updateState(s0);  // orient the gates along the race from the start
}

void RaceStack::onTruthPose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (config_.estimator != "pose_differencing") return;
  estimator_.onPose(t, p, q);
  if (!imu_seen_) recordOdometry(t);  // the estimator node publishes at the pose rate until the IMU starts
}

void RaceStack::onImu(double t, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro) {
  if (!estimator_.onImu(t, accel, gyro)) return;
  imu_seen_ = true;
  recordOdometry(t);  // one odometry message per IMU sample
}

void RaceStack::startVio(double t, const std::map<std::string, Eigen::Vector4d>& bounds, const Eigen::Vector3d& p0,
                         const Eigen::Quaterniond& q0) {
  if (config_.estimator != "vio") return;
  std::vector<VioEkf::MapGate> gates;
  for (const auto& [name, corners] : nominal_) {
    VioEkf::MapGate g;
    g.name = name;
    for (int k = 0; k < 4; ++k)  // as the estimator node reads them from rosparams
      g.corners[k] = corners[k].unaryExpr([](double v) { return asXmlRpcDouble(v); });
    auto it = bounds.find(name);
    if (it != bounds.end()) g.bound = it->second;
    gates.push_back(g);
  }
  estimator_.startVio(perception_.camera(), defaultBodyToCamera(), gates, t, p0, q0);
  recordOdometry(t);
}

void RaceStack::onRange(double t, double range) {
  if (config_.estimator == "vio") estimator_.onRange(t, range);
}

void RaceStack::onPoseMeasurement(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                  const Eigen::Matrix<double, 6, 6>& cov) {
  if (config_.estimator == "ekf") estimator_.onPose(t, p, q, cov);
}

// The odometry messages the perception node has received: it looks up the one nearest to a beacon
// frame's stamp (frames arrive camera.latency after their render).
void RaceStack::recordOdometry(double t) {
  PoseSample s;
  if ((!odom_.empty() && odom_.back().state.t >= t) || !odometry(t, &s.state)) return;
  s.state.t = t;
  s.covariance = estimator_.poseCovariance();  // as /drone_racing/odometry's pose covariance
  odom_.push_back(s);
  while (odom_.size() > 2 && odom_.back().state.t - odom_.front().state.t > kOdometryHistory) odom_.pop_front();
}

// The state as the nodes receive it: nav_msgs/Odometry carries no acceleration.
bool RaceStack::odometry(double t, VehicleState* s) const {
  if (!estimator_.state(t, s)) return false;
  s->a.setZero();
  return true;
}

void RaceStack::onMarkers(double t, const std::vector<MarkerPixel>& markers) {
  if (config_.estimator == "vio") {
    // The gates are the estimator's (estimated with the drone); perception relays them.
    estimator_.onMarkers(t, markers);
    if (!estimator_.vio()) return;
    VioEkf::GateState g;
    for (const auto& e : perception_.estimates())
      if (estimator_.vio()->gate(e.name, &g)) perception_.setJoint(e.name, g.corners, g.std, g.accepted, g.rejected, t);
    // The planner node gets these gates at the next control tick, with the odometry it has then (before
    // the IMU starts, the estimator publishes it at the tick, after the tick's beacons and range).
    gates_pending_ = true;
    return;
  }
  const PoseSample* seen_from = poseNearest(odom_, t, kMaxPoseGap);  // as the perception node
  if (!seen_from) return;
  perception_.update(t, markers, seen_from->state.p, seen_from->state.q, seen_from->covariance);
  planWithGates();
}

void RaceStack::setKnownGates(const std::map<std::string, GateCorners>& truth, KnownGates mode) {
  for (const auto& n : race_gates_)
    if (mode != KnownGates::Off && !truth.count(n)) throw ConfigError("known gates: race gate '" + n + "' missing");
  known_ = truth;
  known_mode_ = mode;
  if (mode != KnownGates::Off) handGates();  // from the first plan on (before a view: perception's prior std)
}

void RaceStack::handGates() {
  for (size_t i = 0; i < race_gates_.size(); ++i) {  // every occurrence of a gate in the race
    const GatePerception::Estimate& e = *perception_.estimate(race_gates_[i]);
    const double std = known_mode_ == KnownGates::Certain ? 0.0 : perception_.uncertainty(e);
    tracker_.setGateCorners(i, known_mode_ == KnownGates::Off ? e.corners : known_.at(race_gates_[i]), std);
  }
}

void RaceStack::planWithGates() {
  if (odom_.empty()) return;
  handGates();
  tracker_.updateState(odom_.back().state);  // the latest state, as the planner node has its latest odometry
  replan();
}

void RaceStack::replan() {
  if (tracker_.plan())
    ++replans_;
  else if (tracker_.haveState() && !tracker_.finished())
    ++failed_plans_;
}

bool RaceStack::command(double t, RateThrustCommand* cmd) {
  recordOdometry(t);  // in lockstep every control tick has its odometry
  if (gates_pending_) {  // vio: the gates of a frame handed over at this tick
    gates_pending_ = false;
    planWithGates();
  }
  VehicleState s;
  if (!odometry(t, &s)) {
    *cmd = hoverCommand(controller_->limits(), t);  // the controller node's fail-safe
    return false;
  }
  // The controller node has the odometry published at this tick: the one recorded (vio: before the
  // tick's beacon and range corrections).
  if (odom_.back().state.t == t) s = odom_.back().state;
  const Trajectory& long_ = tracker_.trajectory();
  if (tracker_.updateState(s) || long_.empty()) replan();
  // Odometry carries no acceleration: use the reference's, as the short-horizon node does.
  const bool in_short = !short_.empty() && t >= short_.t0() && t <= short_.endTime();
  if (!long_.empty()) s.a = in_short ? short_.derivative(t, 2) : long_.derivative(t, 2);
  if (long_.empty()) {
    // Nothing to fly yet: hold the position where the state first appeared.
    ref_ = FlatReference();
    ref_.t = t;
    ref_.p = s.p;
    ref_.yaw = yawOf(s.q);
  } else if (short_planner_.update(long_, s, &short_)) {
    ref_ = short_.reference(t);
  } else if (!short_.empty()) {
    ref_ = short_.reference(t);  // keep the last good short horizon
  } else {
    ref_ = long_.reference(t);
  }
  *cmd = controller_->compute(s, ref_);
  if (!std::isfinite(first_command_t_)) first_command_t_ = t;
  cmd->thrust = armingThrust(cmd->thrust, t - first_command_t_, config_.arm_duration, controller_->limits());
  cmd->t = t;
  return true;
}

}  // namespace dr
