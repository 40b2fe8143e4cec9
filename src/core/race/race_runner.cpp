#include "race/race_runner.h"

#include <cstdio>
#include <limits>
#include <map>

#include "common/so3.h"

namespace dr {

std::string splitSRole(const std::vector<Gate>& gates, int i) {
  auto stacked = [&](int a) {  // gate a and a + 1 form a split-S
    if (a < 0 || a + 1 >= static_cast<int>(gates.size())) return false;
    const Eigen::Vector3d d = gates[a].center() - gates[a + 1].center();
    return d.head<2>().norm() < 1.5 && d.z() >= 2.0 && gates[a].normal().head<2>().norm() > 0.5;
  };
  return stacked(i) ? "upper" : stacked(i - 1) ? "lower" : "";
}

std::string frameSide(const Gate& gate, const Eigen::Vector3d& heading, const Eigen::Vector3d& p) {
  Eigen::Vector3d up = gate.heightAxis(), width = gate.widthAxis();
  if (std::abs(up.z()) < std::abs(width.z())) std::swap(up, width);  // a gate tilted past 45 deg
  if (up.z() < 0) up = -up;
  if (up.cross(heading).dot(width) < 0) width = -width;  // width points left
  const Eigen::Vector3d d = p - gate.center();
  const double h = d.dot(up), w = d.dot(width);  // the bar whose edge the point is nearest beyond (or least inside)
  if (std::abs(h) - gate.halfHeight() >= std::abs(w) - gate.halfWidth()) return h > 0 ? "top" : "bottom";
  return w > 0 ? "left" : "right";
}

std::string RaceRunResult::Failure::summary() const {
  if (kind.empty()) return "";
  char b[256];
  std::string what = kind == "collision" ? "collision with " + gate + " (" + (role.empty() ? "" : "split-S " + role + ", ") +
                                               side + " bar)"
                     : kind == "ground"  ? "ground before " + gate
                     : kind == "skipped" ? "skipped " + gate
                                         : kind + " before " + gate;
  std::snprintf(b, sizeof b, " at %.1f m/s, %.2f m off the reference, gate estimate off %.2f m%s", speed, tracking_error,
                gate_error, gate_seen ? "" : ", gate never seen");
  return what + b;
}

RaceRunResult::Failure classifyFailure(const Course& course, const Referee& ref, const Quadrotor::State& s,
                                      const RaceStack& stack) {
  RaceRunResult::Failure f;
  const std::vector<Gate> race_gates = course.trueRaceGates();
  const auto& results = ref.gates();
  const auto skipped = std::find_if(results.begin(), results.end(), [](const auto& r) { return r.failed; });
  int gi = skipped != results.end() ? static_cast<int>(skipped - results.begin())
                                    : std::min(ref.nextGate(), static_cast<int>(race_gates.size()) - 1);
  if (ref.outcome() == Referee::Outcome::Collision) {
    f.kind = ref.collisionWith() == "ground" ? "ground" : "collision";
    if (f.kind == "collision") {  // the gate hit (a race gate's index when it is one, else any gate of the hall)
      const auto hit = std::find_if(race_gates.begin() + std::max(0, gi - 1), race_gates.end(),
                                    [&](const Gate& g) { return g.name == ref.collisionWith(); });
      if (hit != race_gates.end()) gi = static_cast<int>(hit - race_gates.begin());
    }
  } else if (ref.outcome() == Referee::Outcome::Timeout || ref.outcome() == Referee::Outcome::Interrupted) {
    f.kind = Referee::outcomeName(ref.outcome());  // timeout | interrupted
  } else if (ref.gatesPassed() < static_cast<int>(ref.gates().size())) {
    f.kind = "skipped";
  }
  if (f.kind.empty() || gi < 0) return f;
  f.gate = f.kind == "collision" ? ref.collisionWith() : race_gates[gi].name;
  const Gate& g = course.trueGate(f.gate);
  f.role = race_gates[gi].name == f.gate ? splitSRole(race_gates, gi) : "";
  Eigen::Vector3d heading = g.normal();
  if (heading.dot(s.v) < 0) heading = -heading;
  f.side = f.kind == "collision" ? frameSide(g, heading, s.p) : "";
  f.speed = s.v.norm();
  f.tracking_error = (s.p - stack.reference().p).norm();
  if (const auto* e = stack.perception().estimate(f.gate)) {
    f.gate_error = (e->center - g.center()).norm();
    f.gate_seen = e->accepted > 0;
  }
  return f;
}

StackFeed::StackFeed(const SimParams& sim_params, const RaceConfig& config, uint64_t noise_seed)
    : range_max_(sim_params.range_max),
      pose_sensor_(config.estimator != "ekf" ? nullptr : std::make_unique<PoseSensor>(PoseSensor::Params::fromYaml(
          YamlFile::load(config.estimator_file).child("pose_sensor")), noise_seed + 7)) {}

void StackFeed::start(const Course& course, double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                      RaceStack& stack) {
  auto x = [](double v) { return asXmlRpcDouble(v); };  // as the estimator node reads them (common/ros_common.h)
  const Eigen::Vector3d p0 = course.initPosition().unaryExpr(x);
  const Eigen::Quaterniond q0 = Eigen::Quaterniond(course.initOrientation().coeffs().unaryExpr(x)).normalized();
  stack.startEkf(stampTime(t), p0, q0);
  deliver(t, p, q, {}, stack);
  if (stack.config().estimator != "vio") return;
  std::map<std::string, Eigen::Vector4d> bounds;
  for (const Gate& g : course.nominalGates())
    bounds[g.name] = Eigen::Vector4d(x(g.perturbation_bound.x()), x(g.perturbation_bound.y()), x(g.bound_dz),
                                     x(g.perturbation_bound.z()) * M_PI / 180.0);
  stack.startVio(stampTime(t), bounds, p0, q0);
}

void StackFeed::deliver(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Simulator::StepOutput& out,
                        RaceStack& stack) {
  stack.onTruthPose(stampTime(t), p, q);
  if (pose_sensor_) {
    pose_sensor_->push(t, p, q);
    for (const PoseMeasurement& m : pose_sensor_->poll(t)) stack.onPoseMeasurement(stampTime(m.t), m.p, m.q, m.covariance);
  }
  if (out.imu) stack.onImu(stampTime(out.imu_sample.t), out.imu_sample.accel, out.imu_sample.gyro);
  if (out.camera) {
    std::vector<MarkerPixel> pixels;  // as FlightGoggles' IRMarker carries them (float32), as the perception node gets them
    for (const auto& m : out.markers) pixels.push_back({m.gate, m.id, m.px.unaryExpr([](double v) { return asFloat32(v); })});
    stack.onMarkers(stampTime(out.camera_stamp), pixels);  // the render time (= now without latency)
  }
  if (out.range)  // as sensor_msgs/Range carries it (float32, FlightGoggles' negative convention)
    stack.onRange(stampTime(t), rangeFromFlightGoggles(asFloat32(flightgogglesRange(out.range_value, range_max_)), range_max_));
}
namespace {
// The gate estimates the beacon frame stamped t updated, against the truth (RaceRunResult::gate_nees).
void addGateNees(const Course& course, const RaceStack& stack, const Quadrotor::State& truth, double t, NeesSum* out) {
  for (const auto& e : stack.perception().estimates()) {
    if (e.accepted == 0 || e.last_update != t) continue;
    const Eigen::Vector3d error = e.center - course.trueGate(e.name).center();
    VioEkf::GateState g;
    if (e.joint && stack.estimator().vio() && stack.estimator().vio()->gate(e.name, &g))
      out->add(error - (stack.estimator().vio()->position() - truth.p), g.covariance);
    else
      out->add(error, e.covariance.topLeftCorner<3, 3>());
  }
}
}  // namespace

RaceRunResult flyRace(const SimParams& sim_params, const Course& course, const RaceConfig& config,
                      const RaceRunOptions& options) {
  RaceSession session(sim_params, course, options.noise_seed,
                      {std::max(1, config.control_decimation), options.max_sim_time, options.linger, true});
  Simulator& sim = session.sim();
  std::map<std::string, GateCorners> nominal;
  for (const Gate& g : course.nominalGates()) nominal[g.name] = g.corners;
  RaceStack stack(config, nominal, course.raceGateNames(), course.initPosition());
  if (options.known_gates != RaceStack::KnownGates::Off) {
    std::map<std::string, GateCorners> truth;
    for (const Gate& g : course.trueGates()) truth[g.name] = g.corners;
    stack.setKnownGates(truth, options.known_gates);
  }
  StackFeed feed(sim_params, config, options.noise_seed);
  feed.start(course, sim.time(), sim.quadrotor().state().p, sim.quadrotor().state().q, stack);
  RaceRunResult result{sim.referee(), 0, {}, 0.0, {}, {}};
  std::map<std::string, double> error_at_pass;  // per gate: the worst over its passes
  while (!session.done()) {
    if (session.controlTick()) {
      RateThrustCommand cmd;
      stack.command(stampTime(sim.time()), &cmd);  // times as the nodes get them
      session.offer(&cmd, sim.time());
      session.takeCommand();
    }
    const int passed_before = sim.referee().nextGate();
    const Simulator::StepOutput out = session.step();
    for (int g = passed_before; g < sim.referee().nextGate(); ++g) {  // gates the referee just counted
      const auto& e = *stack.perception().estimate(course.raceGateNames()[g]);
      const double err = (e.center - course.trueGate(e.name).center()).norm();
      auto it = error_at_pass.find(e.name);
      if (it == error_at_pass.end() || err > it->second) error_at_pass[e.name] = err;
    }
    feed.deliver(sim.time(), sim.quadrotor().state().p, sim.quadrotor().state().q, out, stack);
    if (out.camera) addGateNees(course, stack, sim.quadrotor().state(), stampTime(out.camera_stamp), &result.gate_nees);
    Eigen::Matrix<double, 9, 1> last_error = Eigen::Matrix<double, 9, 1>::Constant(NAN), last_std = last_error;
    VehicleState est;
    if (out.camera && config.estimator != "pose_differencing" && sim.quadrotor().armed() && stack.estimator().state(&est)) {
      const auto& s = sim.quadrotor().state();
      Eigen::Matrix<double, 9, 1> err;
      err << s.p - est.p, s.v - est.v, logq(est.q.conjugate() * s.q);
      const Eigen::Matrix<double, 9, 9> P = stack.estimator().covariance().topLeftCorner<9, 9>();
      auto& r = result.estimation;
      for (int b = 0; b < 3; ++b) {
        r.sq_error[b] += err.segment<3>(3 * b).squaredNorm();
        r.nees[b].add(err.segment<3>(3 * b), P.block<3, 3>(3 * b, 3 * b));
      }
      r.nees[3].add(err, P);
      r.max_position_error = std::max(r.max_position_error, err.head<3>().norm());
      ++r.samples;
      last_error = err, last_std = P.diagonal().cwiseSqrt();
    }
    if (out.camera && options.record) {
      const auto& s = sim.quadrotor().state();
      std::vector<double> err, sd;
      for (const auto& e : stack.perception().estimates()) {
        err.push_back((e.center - course.trueGate(e.name).center()).norm());
        sd.push_back(stack.perception().uncertainty(e));
      }
      result.log.push_back({sim.time(), s.p, s.v, stack.reference().p, err, yawOf(s.q), stack.reference().yaw,
                            last_error, last_std, sd});
    }
    if (options.verbose && sim.steps() % 960 == 0) {
      const auto& s = sim.quadrotor().state();
      const auto& r = stack.reference();
      std::printf("  t %6.2f p (%6.2f %6.2f %5.2f) |v| %5.2f ref (%6.2f %6.2f %5.2f) next gate %d replans %d failed %d\n",
                  sim.time(), s.p.x(), s.p.y(), s.p.z(), s.v.norm(), r.p.x(), r.p.y(), r.p.z(),
                  stack.longHorizon().nextGate(), stack.replans(), stack.failedPlans());
      std::fflush(stdout);
    }
    if (session.lingering() && sim.referee().outcome() == Referee::Outcome::Completed) {
      const ControllerStage::Mode m = stack.controller().mode();
      result.failsafe_after_finish |= m == ControllerStage::Mode::ReferenceLost || m == ControllerStage::Mode::StateLost;
    }
  }
  result.referee = sim.referee();  // the referee stops at the finish
  if (sim.referee().outcome() == Referee::Outcome::Completed) result.after_finish = sim.collisionAfterFinish();
  result.failure = classifyFailure(course, result.referee, sim.quadrotor().state(), stack);
  result.invalid_commands = sim.invalidCommands();
  if (const DragEstimator* d = stack.longStage().dragEstimator()) {
    result.drag_estimate = d->estimate();
    result.drag_planned = stack.longStage().drag();
  }
  result.pixel_std = stack.estimator().vio() ? stack.estimator().vio()->pixelStd() : stack.perception().pixelStd();
  for (const auto& e : stack.perception().estimates()) {
    const double err = (e.center - course.trueGate(e.name).center()).norm();
    result.maxGateError = std::max(result.maxGateError, err);
    auto it = error_at_pass.find(e.name);
    result.gates.push_back({e.name, e.accepted, e.rejected, err,
                            it == error_at_pass.end() ? std::numeric_limits<double>::quiet_NaN() : it->second});
  }
  return result;
}

}  // namespace dr
