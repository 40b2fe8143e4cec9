#include "racing.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace dr::python {

std::string configDir(const std::string& given) { return given.empty() ? repositoryRoot() + "/config" : given; }

SimParams simParams(const SimOptions& o) {
  SimParams p = SimParams::fromYaml(loadConfig(configDir(o.config_dir) + "/vehicle/flightgoggles.yaml", ConfigKind::Vehicle));
  p.camera_enabled = o.camera;
  if (o.pixel_noise >= 0) p.camera.pixel_noise_std = o.pixel_noise;
  if (o.dropout >= 0) p.camera.dropout_probability = o.dropout;
  if (o.mislabel >= 0) p.camera.mislabel_probability = o.mislabel;
  return p;
}

Drone::Drone(const Course& course, const SimOptions& options)
    : course_(course), opt_(options), params_(simParams(options)) {
  if (opt_.steps_per_command < 1) throw std::invalid_argument("steps_per_command must be >= 1");
  reset(1);
}

void Drone::reset(uint64_t noise_seed) {
  noise_seed_ = noise_seed;
  session_ = std::make_unique<RaceSession>(params_, course_, noise_seed,
                                           RaceSession::Params{opt_.steps_per_command, opt_.max_time, 0.0, true});
  sim_ = &session_->sim();
  frame_ = Frame();
  summarize();
}

bool Drone::step(RateThrustCommand cmd) {
  cmd.t = stampTime(sim_->time());  // as the racer stamps its commands (RaceStack::command)
  session_->offer(&cmd, sim_->time());
  const bool taken = session_->takeCommand();
  frame_.initial = false;
  frame_.collision = false;
  frame_.steps.clear();
  for (int k = 0; k < opt_.steps_per_command && !session_->done(); ++k) {
    Simulator::StepOutput out = session_->step();
    frame_.collision = frame_.collision || out.collision;
    if (!opt_.keep_steps) continue;
    const Quadrotor::State& s = sim_->quadrotor().state();
    frame_.steps.push_back({sim_->time(), s.p, s.v, s.q, std::move(out)});
  }
  summarize();
  return taken;
}

void Drone::summarize() {
  const Referee& r = sim_->referee();
  frame_.t = sim_->time();
  frame_.state = sim_->quadrotor().state();
  frame_.finished = r.finished();
  frame_.gates_passed = r.gatesPassed();
  frame_.next_gate = r.nextGate();
  frame_.outcome = Referee::outcomeName(r.outcome());
  frame_.lap_time = r.outcome() == Referee::Outcome::Completed ? r.lapTime() : NAN;
}

namespace {
std::map<std::string, GateCorners> cornersOf(const std::vector<Gate>& gates) {
  std::map<std::string, GateCorners> m;
  for (const Gate& g : gates) m[g.name] = g.corners;
  return m;
}
}  // namespace

Racer::Racer(const Course& course, const RaceConfig& config, uint64_t noise_seed)
    : course_(course),
      stack_(config, cornersOf(course.nominalGates()), course.raceGateNames(), course.initPosition()),
      feed_(SimParams::fromYaml(loadConfig(config.vehicle, ConfigKind::Vehicle)), config, noise_seed) {}

void Racer::observe(const Frame& f) {
  if (!started_) {
    if (!f.initial) throw std::invalid_argument("a Racer starts on a run's first frame (Simulator.reset's)");
    feed_.start(course_, f.t, f.state.p, f.state.q, stack_);
    started_ = true;
    last_t_ = f.t;
    return;
  }
  if (f.t < last_t_) throw std::invalid_argument("the frame is older than the racer's last one (a new run needs a new Racer)");
  if (f.steps.empty() && f.t > last_t_)
    throw std::invalid_argument("the frame has no physics steps (a Simulator made with keep_steps=False)");
  for (const StepRecord& s : f.steps)
    if (s.t > last_t_) {
      feed_.deliver(s.t, s.p, s.q, s.out, stack_);
      last_t_ = s.t;
    }
}

RateThrustCommand Racer::act(const Frame& f) {
  observe(f);
  RateThrustCommand c;
  stack_.command(stampTime(f.t), &c);  // times as the nodes get them
  return c;
}

Report report(const Simulator& sim, const RaceStack& stack) {
  Report r{sim.referee(), classifyFailure(sim.course(), sim.referee(), sim.quadrotor().state(), stack), 0.0};
  for (const auto& e : stack.perception().estimates())
    r.max_gate_error = std::max(r.max_gate_error, (e.center - sim.course().trueGate(e.name).center()).norm());
  return r;
}

Envs::Envs(const Course& course, int n, const SimOptions& sim, const EnvOptions& env)
    : course_(course), sim_opt_(sim), opt_(env) {
  if (n < 1 || n > 100000) throw std::invalid_argument("num_envs must be within 1..100000");
  if (opt_.gates_ahead < 1 || opt_.gates_ahead > 100) throw std::invalid_argument("gates_ahead must be within 1..100");
  sim_opt_.camera = sim.camera || env.pixels;
  sim_opt_.keep_steps = sim.keep_steps || env.pixels || env.ekf_state;
  params_ = simParams(sim_opt_);
  if (opt_.ekf_state) {
    const YamlFile est = YamlFile::load(configDir(sim.config_dir) + "/estimator.yaml");
    ekf_params_ = StateEstimatorParams::fromYaml(est, YamlFile::load(configDir(sim.config_dir) + "/vehicle/flightgoggles.yaml"), "ekf");
    pose_params_ = PoseSensor::Params::fromYaml(est.child("pose_sensor"));
  }
  rate_scale_ = params_.vehicle.rate_input_max;
  thrust_scale_ = params_.vehicle.maxThrust();
  slots_.resize(n);
  for (int i = 0; i < n; ++i) {
    slots_[i].drone = std::make_unique<Drone>(course_, sim_opt_);
    start(i, -1, 1);
  }
}

int Envs::obsSize() const { return 18 + 12 * opt_.gates_ahead * (opt_.pixels ? 2 : 1); }

void Envs::reset(int i, int64_t course_seed, uint64_t noise_seed, float* obs) {
  if (i < 0 || i >= size()) throw std::out_of_range("no environment " + std::to_string(i));
  slots_[i].rng.seed(static_cast<uint64_t>(course_seed));
  start(i, course_seed, noise_seed);
  observe(slots_[i], obs);
}

void Envs::start(int i, int64_t course_seed, uint64_t noise_seed) {
  Slot& s = slots_[i];
  Course& c = s.drone->course();
  if (course_seed < 0) c.setTrueNominal();
  else c.setTrueFromSeed(static_cast<uint64_t>(course_seed), opt_.bound_scale);
  s.drone->reset(noise_seed);
  s.centres.clear();
  s.path.clear();
  s.seen.clear();
  Eigen::Vector3d last = c.initPosition();
  for (const Gate& g : c.trueRaceGates()) {
    s.centres.push_back(g.center());
    s.path.push_back((s.path.empty() ? 0.0 : s.path.back()) + (g.center() - last).norm());
    last = g.center();
  }
  for (const Gate& g : opt_.nominal_gates ? c.nominalRaceGates() : c.trueRaceGates()) s.seen.push_back(g.corners);
  s.markers.clear();
  if (opt_.ekf_state) {
    s.ekf = std::make_unique<StateEstimator>(ekf_params_);
    s.pose_sensor = std::make_unique<PoseSensor>(pose_params_, noise_seed + 7);
    const Quadrotor::State& q = s.drone->frame().state;
    s.pose_sensor->push(s.drone->frame().t, q.p, q.q);
  }
  s.progress = progressOf(s);
  s.done = false;
}

double Envs::progressOf(const Slot& s) const {
  const int k = s.drone->frame().next_gate, n = static_cast<int>(s.centres.size());
  if (k >= n) return s.path.back();
  return s.path[k] - (s.drone->frame().state.p - s.centres[k]).norm();
}

void Envs::feedSensors(Slot& s) {
  for (const StepRecord& r : s.drone->frame().steps) {
    if (s.ekf) {
      s.pose_sensor->push(r.t, r.p, r.q);
      for (const PoseMeasurement& m : s.pose_sensor->poll(r.t)) s.ekf->onPose(m.t, m.p, m.q, m.covariance);
      if (r.out.imu) s.ekf->onImu(r.out.imu_sample.t, r.out.imu_sample.accel, r.out.imu_sample.gyro);
    }
    if (r.out.camera) s.markers = r.out.markers;
  }
}

void Envs::observe(Slot& s, float* o) const {
  const Frame& f = s.drone->frame();
  Eigen::Vector3d p = f.state.p, v = f.state.v, w = f.state.w;
  Eigen::Quaterniond q = f.state.q;
  if (s.ekf) {
    VehicleState e;
    if (s.ekf->state(&e)) p = e.p, v = e.v, w = e.w, q = e.q;
    else p = course_.initPosition(), v.setZero(), w.setZero(), q = course_.initOrientation();  // not initialised yet
  }
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d vb = R.transpose() * v;
  for (int j = 0; j < 3; ++j) o[j] = p[j], o[3 + j] = vb[j], o[15 + j] = w[j];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) o[6 + 3 * r + c] = R(r, c);
  const int n = static_cast<int>(s.seen.size()), K = opt_.gates_ahead;
  float* g = o + 18;
  float* px = g + 12 * K;
  for (int j = 0; j < K; ++j) {
    const int gi = std::min(f.next_gate + j, n - 1);
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d b = R.transpose() * (s.seen[gi][c] - p);
      for (int d = 0; d < 3; ++d) g[12 * j + 3 * c + d] = b[d];
    }
    if (!opt_.pixels) continue;
    std::fill(px + 12 * j, px + 12 * (j + 1), 0.0f);
    const std::string& name = course_.raceGateNames()[gi];
    for (const IRMarkerObs& m : s.markers)
      if (m.gate == name && m.id >= 1 && m.id <= 4) {
        float* e = px + 12 * j + 3 * (m.id - 1);
        e[0] = std::clamp(m.px.x() / params_.camera.width, 0.0, 1.0);  // pixel noise may reach past the edge
        e[1] = std::clamp(m.px.y() / params_.camera.height, 0.0, 1.0);
        e[2] = 1.0f;
      }
  }
}

RateThrustCommand Envs::command(const double* a) const {
  RateThrustCommand c;
  for (int j = 0; j < 3; ++j) c.rates[j] = std::clamp(a[j], -1.0, 1.0) * rate_scale_;
  c.thrust = (std::clamp(a[3], -1.0, 1.0) + 1.0) * 0.5 * thrust_scale_;
  return c;
}

void Envs::action(const RateThrustCommand& c, double* a) const {
  double x[4] = {c.rates[0] / rate_scale_, c.rates[1] / rate_scale_, c.rates[2] / rate_scale_,
                 2.0 * c.thrust / thrust_scale_ - 1.0};
  const double want[4] = {c.rates[0], c.rates[1], c.rates[2], c.thrust};
  for (int j = 0; j < 4; ++j) {  // the nearest value that command() maps to exactly this command, if within 8 ulps
    x[j] = std::clamp(x[j], -1.0, 1.0);
    double best = x[j];
    auto err = [&](double v) {
      double t[4] = {x[0], x[1], x[2], x[3]};
      t[j] = v;
      const RateThrustCommand r = command(t);
      return std::abs((j < 3 ? r.rates[j] : r.thrust) - want[j]);
    };
    for (double dir : {-2.0, 2.0})
      for (double v = x[j], k = 0; k < 8 && err(best) > 0; ++k) {
        v = std::nextafter(v, dir);
        if (err(v) < err(best)) best = v;
      }
    x[j] = best;
    a[j] = best;
  }
}

void Envs::step(const double* actions, float* obs, double* reward, bool* terminated, bool* truncated) {
  for (int i = 0; i < size(); ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(actions[4 * i + j]))
        throw std::invalid_argument("action of environment " + std::to_string(i) + " is not finite (element " +
                                    std::to_string(j) + ": " + std::to_string(actions[4 * i + j]) + ")");
  const int D = obsSize();
  for (int i = 0; i < size(); ++i) {
    Slot& s = slots_[i];
    reward[i] = 0;
    terminated[i] = truncated[i] = false;
    if (s.done && opt_.autoreset) {  // the step after the end: a new draw, this action ignored
      const int64_t seed = static_cast<int64_t>(s.rng() >> 33);
      start(i, seed, static_cast<uint64_t>(seed) + 1);
      observe(s, obs + static_cast<size_t>(D) * i);
      continue;
    }
    s.drone->step(command(actions + 4 * i));
    feedSensors(s);
    const Frame& f = s.drone->frame();
    const double progress = progressOf(s);
    reward[i] = progress - s.progress - opt_.rate_penalty * f.state.w.norm() - (f.collision ? opt_.collision_penalty : 0.0);
    s.progress = progress;
    const Referee::Outcome out = s.drone->sim().referee().outcome();
    terminated[i] = out == Referee::Outcome::Completed || out == Referee::Outcome::Collision;
    truncated[i] = out == Referee::Outcome::Timeout || out == Referee::Outcome::Interrupted;
    s.done = terminated[i] || truncated[i];
    observe(s, obs + static_cast<size_t>(D) * i);
  }
}

double bareLoop(const Course& course, int n, long periods, const SimOptions& sim, const std::vector<double>& c) {
  if (c.size() != 4) throw std::invalid_argument("bare_loop: the command is 4 numbers (body rates, thrust)");
  const SimParams p = simParams(sim);
  std::vector<std::unique_ptr<Simulator>> sims;
  for (int i = 0; i < n; ++i) sims.push_back(std::make_unique<Simulator>(p, course, i + 1));
  RateThrustCommand cmd;
  cmd.rates = Eigen::Vector3d(c[0], c[1], c[2]);
  cmd.thrust = c[3];
  long restarts = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < periods; ++k)
    for (auto& s : sims) {
      cmd.t = s->time();
      s->setCommand(cmd);
      for (int j = 0; j < sim.steps_per_command; ++j)
        if (s->step().finished || (sim.max_time > 0 && s->time() >= sim.max_time)) {
          s = std::make_unique<Simulator>(p, course, ++restarts + n);
          break;
        }
    }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace dr::python
