// drone_racing.core: the ROS-free core in Python (pybind11). Courses, the simulator one control period per
// step, the built-in racer as a policy, the batch racer's race, and the vectorised environment's C++ loop.
// numpy arrays in and out; a ConfigError of the core (file, key, allowed range) is drone_racing.core.ConfigError,
// a subclass of ValueError; bad arguments raise ValueError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdio>
#include <stdexcept>

#include "racing.h"

namespace py = pybind11;
using namespace pybind11::literals;
using namespace dr;
using namespace dr::python;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

py::array_t<double> quat(const Eigen::Quaterniond& q) { return vec(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())); }

py::array_t<double> corners(const std::vector<Gate>& gates) {
  py::array_t<double> a({static_cast<py::ssize_t>(gates.size()), py::ssize_t(4), py::ssize_t(3)});
  auto m = a.mutable_unchecked<3>();
  for (size_t i = 0; i < gates.size(); ++i)
    for (int c = 0; c < 4; ++c)
      for (int d = 0; d < 3; ++d) m(i, c, d) = gates[i].corners[c][d];
  return a;
}

// A finite vector of n numbers from Python, else ValueError naming `what`.
Eigen::VectorXd finiteVector(const py::object& o, int n, const char* what) {
  Array a;
  try {
    a = o.cast<Array>();
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(what) + " must be numbers");
  }
  if (a.ndim() > 1 || a.size() != n)
    throw py::value_error(std::string(what) + " must hold " + std::to_string(n) + " numbers, got shape " +
                          py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())))).cast<std::string>());
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data(), n);
  if (!v.allFinite()) throw py::value_error(std::string(what) + " must be finite");
  return v;
}

RateThrustCommand commandOf(const py::object& rates, double thrust) {
  RateThrustCommand c;
  c.rates = finiteVector(rates, 3, "body rates");
  if (!std::isfinite(thrust) || thrust < 0) throw py::value_error("thrust must be finite and >= 0 N");
  c.thrust = thrust;
  return c;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// A batch_racer CSV row's race fields (the same names), from a finished run.
py::dict reportDict(const Report& r, const Course& course) {
  const Referee& ref = r.referee;
  const bool completed = ref.outcome() == Referee::Outcome::Completed;
  std::vector<double> times;
  std::string text;
  for (const auto& g : ref.gates()) {
    times.push_back(g.passed ? g.time : NAN);
    text += (text.empty() ? "" : ";") + (g.passed ? fmt("%.4f", g.time) : std::string("nan"));
  }
  const auto& f = r.failure;
  return py::dict("outcome"_a = Referee::outcomeName(ref.outcome()), "gates_passed"_a = ref.gatesPassed(),
                  "gates_total"_a = ref.gates().size(), "all_gates"_a = ref.gatesPassed() == static_cast<int>(ref.gates().size()),
                  "lap_time"_a = completed ? ref.lapTime() : NAN, "score"_a = ref.score(), "max_speed"_a = ref.maxSpeed(),
                  "mean_speed"_a = ref.meanSpeed(), "collision_with"_a = ref.collisionWith(), "end_time"_a = ref.raceTime(),
                  "gate_times"_a = times, "gate_times_text"_a = text, "max_gate_error"_a = r.max_gate_error,
                  "course"_a = course.challengeName(), "laps_completed"_a = ref.lapsCompleted(), "failure"_a = f.kind,
                  "failure_gate"_a = f.gate, "failure_role"_a = f.role, "failure_side"_a = f.side,
                  "failure_speed"_a = f.speed, "failure_tracking_error"_a = f.tracking_error,
                  "failure_gate_error"_a = f.gate_error, "failure_gate_seen"_a = f.gate_seen,
                  "summary"_a = f.summary());
}

RaceConfig raceConfig(const std::string& config_dir, const std::string& controller, const std::string& estimator,
                      const std::string& profile, const std::string& perception, int decimation) {
  if (controller != "geometric" && controller != "small_angle")
    throw py::value_error("controller '" + controller + "' is not geometric or small_angle");
  if (estimator != "pose_differencing" && estimator != "ekf" && estimator != "vio")
    throw py::value_error("estimator '" + estimator + "' is not pose_differencing, ekf or vio");
  if (decimation < 1 || decimation > 100) throw py::value_error("decimation must be within 1..100");
  RaceConfig c = RaceConfig::defaults(configDir(config_dir));
  if (!profile.empty()) c.profile = profile;
  if (!perception.empty()) c.perception_file = perception;
  c.controller = controller, c.estimator = estimator, c.control_decimation = decimation;
  return c;
}

SimOptions simOptions(const std::string& config_dir, int steps, bool camera, double pixel_noise, double dropout,
                      double mislabel, double max_time, bool keep_steps) {
  for (double v : {pixel_noise, dropout, mislabel, max_time})
    if (!std::isfinite(v)) throw py::value_error("simulator options must be finite");
  if (dropout > 1 || mislabel > 1) throw py::value_error("dropout and mislabel are probabilities (<= 1)");
  if (steps < 1 || steps > 100) throw py::value_error("steps_per_command must be within 1..100");
  SimOptions o;
  o.config_dir = config_dir, o.steps_per_command = steps, o.camera = camera, o.pixel_noise = pixel_noise;
  o.dropout = dropout, o.mislabel = mislabel, o.max_time = max_time, o.keep_steps = keep_steps;
  return o;
}

// The true gates of a run: a seeded draw, a FlightGoggles gate file (gate_locations_* or perturbed_gates_*), or nominal.
void setTrueGates(Course& c, const py::object& seed, const py::object& gates, double bound_scale) {
  if (!seed.is_none() && !gates.is_none()) throw py::value_error("give a seed or a gates file, not both");
  if (!std::isfinite(bound_scale) || bound_scale < 0.01 || bound_scale > 100)
    throw py::value_error("bound_scale must be within [0.01, 100]");
  if (!seed.is_none()) {
    const long long s = seed.cast<long long>();
    if (s < 0) throw py::value_error("seed must be >= 0");
    c.setTrueFromSeed(static_cast<uint64_t>(s), bound_scale);
  } else if (!gates.is_none()) {
    const std::string f = py::str(gates);
    const std::string base = f.substr(f.find_last_of('/') + 1);
    if (base.rfind("perturbed_gates", 0) == 0) c.setTrueFromPerturbation(f, bound_scale);
    else c.setTrueFromLocations(f);
  }
}

template <typename T>
T* rowData(py::array_t<T, py::array::c_style>& a, py::ssize_t rows, py::ssize_t cols, const char* what) {
  if (a.ndim() != (cols ? 2 : 1) || a.shape(0) != rows || (cols && a.shape(1) != cols))
    throw py::value_error(std::string(what) + " has the wrong shape");
  return a.mutable_data();
}

}  // namespace

PYBIND11_MODULE(core, m) {
  m.doc() = "The drone_racing core (simulator, courses, racer) in Python; see docs/python.md.";
  static py::exception<ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      config_error(e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.def("repository_root", &repositoryRoot, "The repository holding config/ ($DR_ROOT, else the source tree).");
  m.def("default_course_file", &Course::defaultFile, "config/courses/alphapilot_final.yaml of the repository.");

  py::class_<Course>(m, "Course", "A race course: gates, order, laps, start, perturbation bounds, true gates.")
      .def_static("load", &Course::loadFile, "path"_a, "data_dir"_a = "",
                  "A course file (config/courses format) or FlightGoggles' pair it names (data_dir: the AlphaPilot data).")
      .def("perturb", [](Course& c, py::object seed, double s) { setTrueGates(c, seed, py::none(), s); }, "seed"_a,
           "bound_scale"_a = 1.0, "True gates: the seeded draw within bound_scale x each gate's bound (batch_racer --seeds).")
      .def("set_true_gates", [](Course& c, const std::string& f, double s) { setTrueGates(c, py::none(), py::str(f), s); },
           "file"_a, "bound_scale"_a = 1.0, "True gates from a gate_locations_*.yaml or perturbed_gates_*.yaml file.")
      .def("set_nominal", &Course::setTrueNominal, "True gates = nominal gates.")
      .def_property_readonly("name", &Course::challengeName)
      .def_property_readonly("laps", &Course::laps)
      .def_property_readonly("gates_per_lap", &Course::gatesPerLap)
      .def_property_readonly("timeout", &Course::timeout)
      .def_property_readonly("true_source", &Course::trueSource)
      .def_property_readonly("race_gate_names", &Course::raceGateNames)
      .def_property_readonly("start_position", [](const Course& c) { return vec(c.initPosition()); })
      .def_property_readonly("start_orientation", [](const Course& c) { return quat(c.initOrientation()); })
      .def("race_gates", [](const Course& c, bool nominal) { return corners(nominal ? c.nominalRaceGates() : c.trueRaceGates()); },
           "nominal"_a = false, "The race gates' corners in race order, (n, 4, 3), m (true, or nominal).")
      .def("gates", [](const Course& c, bool nominal) {
             py::dict d;
             for (const Gate& g : nominal ? c.nominalGates() : c.trueGates()) d[py::str(g.name)] = corners({g})[py::int_(0)];
             return d;
           }, "nominal"_a = false, "Every gate of the hall: name -> corners (4, 3).")
      .def("true_locations_yaml", &Course::trueLocationsYaml)
      .def("copy", [](const Course& c) { return Course(c); });

  py::class_<Frame>(m, "Frame", "One control period of a drone: its state at the end and its physics steps' sensors.")
      .def_readonly("t", &Frame::t)
      .def_readonly("initial", &Frame::initial)
      .def_readonly("collision", &Frame::collision)
      .def_readonly("finished", &Frame::finished)
      .def_readonly("gates_passed", &Frame::gates_passed)
      .def_readonly("next_gate", &Frame::next_gate)
      .def_readonly("outcome", &Frame::outcome)
      .def_readonly("lap_time", &Frame::lap_time)
      .def_property_readonly("position", [](const Frame& f) { return vec(f.state.p); })
      .def_property_readonly("velocity", [](const Frame& f) { return vec(f.state.v); })
      .def_property_readonly("quaternion", [](const Frame& f) { return quat(f.state.q); })
      .def_property_readonly("body_rates", [](const Frame& f) { return vec(f.state.w); })
      .def_property_readonly("rotor_speeds", [](const Frame& f) { return vec(f.state.rotor_speed); })
      .def_property_readonly("steps", [](const Frame& f) { return f.steps.size(); })
      .def_property_readonly("trajectory", [](const Frame& f) {
        py::array_t<double> a({static_cast<py::ssize_t>(f.steps.size()), py::ssize_t(7)});
        auto m = a.mutable_unchecked<2>();
        for (size_t i = 0; i < f.steps.size(); ++i) {
          m(i, 0) = f.steps[i].t;
          for (int d = 0; d < 3; ++d) m(i, 1 + d) = f.steps[i].p[d], m(i, 4 + d) = f.steps[i].v[d];
        }
        return a;
      }, "Per physics step: t, position, velocity (k, 7).")
      .def_property_readonly("imu", [](const Frame& f) {
        std::vector<std::array<double, 7>> rows;
        for (const auto& s : f.steps)
          if (s.out.imu) {
            const ImuSample& i = s.out.imu_sample;
            rows.push_back({i.t, i.accel.x(), i.accel.y(), i.accel.z(), i.gyro.x(), i.gyro.y(), i.gyro.z()});
          }
        py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), py::ssize_t(7)});
        std::copy(rows.begin(), rows.end(), reinterpret_cast<std::array<double, 7>*>(a.mutable_data()));
        return a;
      }, "IMU samples of the period: t, specific force (body, m/s^2), gyro (rad/s) (k, 7); none before arming.")
      .def_property_readonly("markers", [](const Frame& f) -> py::object {
        for (const auto& s : f.steps)
          if (s.out.camera) {
            const auto& ms = s.out.markers;
            py::list gates;
            py::array_t<int> ids(ms.size());
            py::array_t<float> px({static_cast<py::ssize_t>(ms.size()), py::ssize_t(2)});
            for (size_t i = 0; i < ms.size(); ++i) {
              gates.append(ms[i].gate);
              ids.mutable_data()[i] = ms[i].id;
              px.mutable_data()[2 * i] = static_cast<float>(ms[i].px.x());
              px.mutable_data()[2 * i + 1] = static_cast<float>(ms[i].px.y());
            }
            return py::dict("stamp"_a = s.out.camera_stamp, "gates"_a = gates, "ids"_a = ids, "pixels"_a = px);
          }
        return py::none();
      }, "The beacon frame that arrived in the period (stamp, gates, marker ids 1..4, pixels float32 (m, 2)), or None.")
      .def_property_readonly("range", [](const Frame& f) -> py::object {
        for (const auto& s : f.steps)
          if (s.out.range) return py::float_(s.out.range_value);
        return py::none();
      }, "The rangefinder's distance along body -z (m, inf when nothing is within range), or None.");

  py::class_<Drone>(m, "Simulator", "A drone in the simulator of sim_bridge, one control period per step().")
      .def(py::init([](const Course& c, int steps, bool camera, double pixel_noise, double dropout, double mislabel,
                       double max_time, bool keep_steps, const std::string& config_dir) {
             return std::make_unique<Drone>(c, simOptions(config_dir, steps, camera, pixel_noise, dropout, mislabel, max_time, keep_steps));
           }),
           "course"_a, "steps_per_command"_a = 4, "camera"_a = true, "pixel_noise"_a = -1.0, "dropout"_a = -1.0,
           "mislabel"_a = -1.0, "max_time"_a = 0.0, "keep_steps"_a = true, "config_dir"_a = "")
      .def("reset", [](Drone& d, py::object seed, py::object gates, py::object noise_seed, double bound_scale) {
             setTrueGates(d.course(), seed, gates, bound_scale);
             long long n = noise_seed.is_none() ? 1 + (seed.is_none() ? 0 : seed.cast<long long>()) : noise_seed.cast<long long>();
             if (n < 0) throw py::value_error("noise_seed must be >= 0");
             d.reset(static_cast<uint64_t>(n));
             return d.frame();
           }, "seed"_a = py::none(), "gates"_a = py::none(), "noise_seed"_a = py::none(), "bound_scale"_a = 1.0,
           "A new run: true gates from the seeded draw or a gates file (else as they are); noise seed default 1 + seed "
           "(batch_racer's). Returns the first frame.")
      .def("step", [](Drone& d, py::object rates, double thrust) {
             d.step(commandOf(rates, thrust));
             return d.frame();
           }, "rates"_a, "thrust"_a, "One control period holding body rates (rad/s, 3) and collective thrust (N).")
      .def("interrupt", [](Drone& d) { d.sim().interrupt(); })
      .def_property_readonly("frame", &Drone::frame)
      .def_property_readonly("time", [](const Drone& d) { return d.sim().time(); })
      .def_property_readonly("course", [](Drone& d) { return Course(d.course()); })
      .def_property_readonly("noise_seed", &Drone::noiseSeed)
      .def_property_readonly("commands_clamped", [](const Drone& d) { return d.gate().count(CommandGate::Verdict::Clamped); })
      .def_property_readonly("max_thrust", [](const Drone& d) { return d.params().vehicle.maxThrust(); })
      .def_property_readonly("max_body_rate", [](const Drone& d) { return d.params().vehicle.rate_input_max; });

  py::class_<Racer>(m, "Racer", "The built-in racing stack (estimator, perception, planners, controller) as a policy.")
      .def(py::init([](const Course& c, const std::string& controller, const std::string& estimator,
                       const std::string& profile, const std::string& perception, int decimation, long long noise_seed,
                       const std::string& config_dir) {
             if (noise_seed < 0) throw py::value_error("noise_seed must be >= 0");
             return std::make_unique<Racer>(c, raceConfig(config_dir, controller, estimator, profile, perception, decimation),
                                            static_cast<uint64_t>(noise_seed));
           }),
           "course"_a, "controller"_a = "geometric", "estimator"_a = "pose_differencing", "profile"_a = "",
           "perception"_a = "", "decimation"_a = 4, "noise_seed"_a = 1, "config_dir"_a = "")
      .def("observe", &Racer::observe, "frame"_a, "Hand the frame's sensor data to the stack (no command).")
      .def("act", [](Racer& r, const Frame& f) {
             const RateThrustCommand c = r.act(f);
             return py::make_tuple(vec(c.rates), c.thrust);
           }, "frame"_a, "The command (body rates rad/s, thrust N) for the period starting at the frame's end.")
      .def_property_readonly("replans", [](const Racer& r) { return r.stack().replans(); })
      .def_property_readonly("reference_position", [](const Racer& r) { return vec(r.stack().reference().p); });

  m.def("race_report", [](const Drone& d, const Racer& r) { return reportDict(report(d.sim(), r.stack()), d.sim().course()); },
        "simulator"_a, "racer"_a, "What a batch_racer line reports about the run (the CSV's fields).");
  m.def("batch_race", [](const Course& c, long long noise_seed, double max_time, const std::string& controller,
                         const std::string& estimator, const std::string& profile, double pixel_noise, double dropout,
                         bool record, const std::string& config_dir) {
          SimOptions so = simOptions(config_dir, 4, true, pixel_noise, dropout, -1, 0, true);
          RaceRunOptions o;
          o.noise_seed = static_cast<uint64_t>(noise_seed), o.max_sim_time = max_time, o.record = record;
          const RaceRunResult res = flyRace(simParams(so), c, raceConfig(config_dir, controller, estimator, profile, "", 4), o);
          py::dict d = reportDict({res.referee, res.failure, res.maxGateError}, c);
          py::array_t<double> log({static_cast<py::ssize_t>(res.log.size()), py::ssize_t(7)});
          auto m = log.mutable_unchecked<2>();
          for (size_t i = 0; i < res.log.size(); ++i) {
            m(i, 0) = res.log[i].t;
            for (int k = 0; k < 3; ++k) m(i, 1 + k) = res.log[i].p[k], m(i, 4 + k) = res.log[i].v[k];
          }
          d["log"] = log;
          return d;
        },
        "course"_a, "noise_seed"_a = 1, "max_time"_a = 0.0, "controller"_a = "geometric", "estimator"_a = "pose_differencing",
        "profile"_a = "", "pixel_noise"_a = -1.0, "dropout"_a = -1.0, "record"_a = false, "config_dir"_a = "",
        "The batch racer's race (flyRace) on the course's true gates; log: t, position, velocity at each beacon frame.");

  py::class_<Envs>(m, "Envs", "N drones on one course, stepped with normalised actions in one call (the Gymnasium env's core).")
      .def(py::init([](const Course& c, int n, int gates_ahead, bool nominal_gates, bool pixels, bool ekf_state,
                       double collision_penalty, double rate_penalty, bool autoreset, bool camera, bool keep_steps,
                       double max_time, double bound_scale, double pixel_noise, double dropout, const std::string& config_dir) {
             EnvOptions e;
             e.gates_ahead = gates_ahead, e.nominal_gates = nominal_gates, e.pixels = pixels, e.ekf_state = ekf_state;
             if (!std::isfinite(collision_penalty) || !std::isfinite(rate_penalty) || !std::isfinite(bound_scale) ||
                 bound_scale < 0.01 || bound_scale > 100)
               throw py::value_error("penalties must be finite, bound_scale within [0.01, 100]");
             e.collision_penalty = collision_penalty, e.rate_penalty = rate_penalty, e.autoreset = autoreset;
             e.bound_scale = bound_scale;
             return std::make_unique<Envs>(c, n, simOptions(config_dir, 4, camera, pixel_noise, dropout, -1, max_time, keep_steps), e);
           }),
           "course"_a, "num_envs"_a = 1, "gates_ahead"_a = 2, "nominal_gates"_a = false, "pixels"_a = false,
           "ekf_state"_a = false, "collision_penalty"_a = 10.0, "rate_penalty"_a = 0.0, "autoreset"_a = true,
           "camera"_a = false, "keep_steps"_a = false, "max_time"_a = 0.0, "bound_scale"_a = 1.0, "pixel_noise"_a = -1.0,
           "dropout"_a = -1.0, "config_dir"_a = "")
      .def_property_readonly("num_envs", &Envs::size)
      .def_property_readonly("obs_size", &Envs::obsSize)
      .def_property_readonly("gates_ahead", [](const Envs& e) { return e.options().gates_ahead; })
      .def("reset", [](Envs& e, int i, long long course_seed, long long noise_seed, py::array_t<float, py::array::c_style> obs) {
             if (noise_seed < 0) throw py::value_error("noise_seed must be >= 0");
             e.reset(i, course_seed, static_cast<uint64_t>(noise_seed), rowData(obs, e.obsSize(), 0, "obs"));
           }, "i"_a, "course_seed"_a, "noise_seed"_a, "obs"_a)
      .def("step", [](Envs& e, py::object actions, py::array_t<float, py::array::c_style> obs,
                      py::array_t<double, py::array::c_style> reward, py::array_t<bool, py::array::c_style> terminated,
                      py::array_t<bool, py::array::c_style> truncated) {
             Array a;
             try {
               a = actions.cast<Array>();
             } catch (const py::cast_error&) {
               throw py::value_error("actions must be numbers");
             }
             const py::ssize_t n = e.size();
             if (!((a.ndim() == 2 && a.shape(0) == n && a.shape(1) == 4) || (n == 1 && a.ndim() == 1 && a.shape(0) == 4)))
               throw py::value_error("actions must have shape (" + std::to_string(n) + ", 4)");
             e.step(a.data(), rowData(obs, n, e.obsSize(), "obs"), rowData(reward, n, 0, "reward"),
                    rowData(terminated, n, 0, "terminated"), rowData(truncated, n, 0, "truncated"));
           }, "actions"_a, "obs"_a, "reward"_a, "terminated"_a, "truncated"_a)
      .def("command", [](const Envs& e, py::object a) {
             Eigen::VectorXd v = finiteVector(a, 4, "action");
             const RateThrustCommand c = e.command(v.data());
             return py::make_tuple(vec(c.rates), c.thrust);
           }, "action"_a, "The command (rates rad/s, thrust N) an action gives.")
      .def("action", [](const Envs& e, py::object rates, double thrust) {
             Eigen::Vector4d a;
             e.action(commandOf(rates, thrust), a.data());
             return vec(a);
           }, "rates"_a, "thrust"_a, "The action nearest to giving this command (exactly, when one does).")
      .def("info", [](Envs& e, int i, bool frame) {
             if (i < 0 || i >= e.size()) throw py::index_error("no environment " + std::to_string(i));
             const Frame& f = e.drone(i).frame();
             py::dict d("t"_a = f.t, "gates_passed"_a = f.gates_passed, "next_gate"_a = f.next_gate, "outcome"_a = f.outcome,
                        "noise_seed"_a = e.drone(i).noiseSeed());
             if (std::isfinite(f.lap_time)) d["lap_time"] = f.lap_time;
             if (frame) d["frame"] = f;
             return d;
           }, "i"_a, "frame"_a = false, "Environment i's time, gates passed, outcome (lap_time once completed; frame: a copy).")
      .def("simulator", [](Envs& e, int i) -> Drone& {
             if (i < 0 || i >= e.size()) throw py::index_error("no environment " + std::to_string(i));
             return e.drone(i);
           }, "i"_a, py::return_value_policy::reference_internal);

  m.def("bare_loop", [](const Course& c, int n, long periods, bool camera, std::vector<double> command, double max_time) {
          if (n < 1 || periods < 1) throw py::value_error("n and periods must be >= 1");
          return bareLoop(c, n, periods, simOptions("", 4, camera, -1, -1, -1, max_time, false), command);
        },
        "course"_a, "n"_a, "periods"_a, "camera"_a = false, "command"_a, "max_time"_a = 0.0,
        "bench_sim's simulator loop on n drones (each: one command per control period, 4 physics steps, restarted "
        "when its run ends or at max_time s): wall seconds for `periods` periods of every drone.");
}
