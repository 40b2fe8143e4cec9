#include "race/race_stack.h"

namespace dr {

RaceConfig RaceConfig::defaults(const std::string& dir) {
  RaceConfig c;
  c.vehicle = dir + "/vehicle/flightgoggles.yaml";
  c.controller_file = dir + "/controller.yaml";
  c.profile = dir + "/profiles/generalist.yaml";  // the race default, as race.launch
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
  return GatePerception(GatePerceptionParams::fromYaml(loadConfig(c.perception_file, ConfigKind::Perception)),
                        CameraIntrinsics::fromYaml(loadConfig(c.vehicle, ConfigKind::Vehicle).child("camera")),
                        defaultBodyToCamera(), nominal, race);
}

std::unique_ptr<Controller> makeControllerOf(const RaceConfig& c) {
  const YamlFile ctrl = loadConfig(c.controller_file, ConfigKind::Controller, c.vehicle);
  return makeController(c.controller, ctrl, ControlLimits::fromYaml(YamlFile::load(c.vehicle), ctrl));
}
}  // namespace

RaceStack::RaceStack(const RaceConfig& config, const std::map<std::string, GateCorners>& nominal,
                     const std::vector<std::string>& race_gates, const Eigen::Vector3d& start)
    : config_(config),
      planner_params_(PlannerParams::fromYaml(loadConfig(config.profile, ConfigKind::Profile))),
      estimator_(StateEstimatorParams::fromYaml(loadConfig(config.estimator_file, ConfigKind::Estimator, config.vehicle),
                                                YamlFile::load(config.vehicle), config.estimator)),
      perception_(makePerception(config, nominal, race_gates)),
      tracker_(planner_params_, race_gates, raceCorners(nominal, race_gates)),
      short_planner_(planner_params_),
      long_(&tracker_, race_gates, planner_params_),
      short_(&short_planner_),
      controller_(makeControllerOf(config), ControllerStageParams::fromYaml(YamlFile::load(config.controller_file))),
      nominal_(nominal) {
  VehicleState s0;
  s0.p = start;
  tracker_.updateState(s0);  // orient the gates along the race from the start
}

void RaceStack::route(const std::optional<Odometry>& o) {
  if (!o) return;
  latest_ = o;
  perception_.odometry(*o);
  long_.odometry(o->state);
}

void RaceStack::onTruthPose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (config_.estimator == "pose_differencing") route(estimator_.pose(t, p, q));
}

void RaceStack::onImu(double t, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro) {
  long_.imu(t, accel);
  route(estimator_.imu(t, accel, gyro));
}

void RaceStack::onPoseMeasurement(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                  const Eigen::Matrix<double, 6, 6>& cov) {
  if (config_.estimator == "ekf") route(estimator_.pose(t, p, q, cov));
}

void RaceStack::startEkf(double t, const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0) {
  if (config_.estimator == "ekf") estimator_.startEkf(t, p0, q0);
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
  estimator_.startVio(perception().camera(), defaultBodyToCamera(), gates, t, p0, q0);
  route(estimator_.tick(t));
}

void RaceStack::onRange(double t, double range) {
  if (config_.estimator == "vio") estimator_.range(t, range);
}

void RaceStack::onMarkers(double t, const std::vector<MarkerPixel>& markers) {
  if (config_.estimator == "vio") {  // the gates are the estimator's (estimated with the drone); perception relays them
    estimator_.markers(t, markers);
    const VioEkf* vio = estimator_.estimator().vio();
    if (!vio) return;
    VioEkf::GateState g;
    for (const auto& e : perception().estimates())
      if (vio->gate(e.name, &g)) perception_.perception().setJoint(e.name, g.corners, g.std, g.accepted, g.rejected, t);
    gates_pending_ = true;
    return;
  }
  gates_pending_ = perception_.beacons(t, markers) || gates_pending_;
}

void RaceStack::setKnownGates(const std::map<std::string, GateCorners>& truth, KnownGates mode) {
  for (const auto& n : tracker_.gates())
    if (mode != KnownGates::Off && !truth.count(n.name))
      throw ConfigError("known gates: race gate '" + n.name + "' missing");
  known_ = truth;
  known_mode_ = mode;
  if (mode != KnownGates::Off) handGates();  // from the first plan on (before a view: perception's prior std)
}

void RaceStack::handGates() {
  std::vector<GateEstimateView> gates = perception_.gates();
  if (known_mode_ != KnownGates::Off)
    for (GateEstimateView& g : gates) {
      g.corners = known_.at(g.name);
      if (known_mode_ == KnownGates::Certain) g.uncertainty = 0.0;
    }
  long_.gates(gates);
}

bool RaceStack::command(double t, RateThrustCommand* cmd) {
  route(estimator_.tick(t));  // in lockstep every control tick has its odometry
  if (gates_pending_ && latest_) {
    gates_pending_ = false;
    handGates();
  }
  if (long_.tick()) short_.longTrajectory(long_.trajectory());
  FlatReference ref;
  if (latest_ && short_.reference(latest_->state, &ref) != ShortHorizonStage::Outcome::None) controller_.reference(ref);
  *cmd = controller_.command(t, t, latest_ ? &latest_->state : nullptr);
  return latest_.has_value();
}

}  // namespace dr
