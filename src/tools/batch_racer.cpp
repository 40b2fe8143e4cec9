// Headless batch racer: flies N races with the same core modules, config files and rates as the
// ROS node graph (race/race_runner), prints progress and a summary, writes one results YAML each (flags: usage()).
//   --data DIR: FlightGoggles' AlphaPilot files (default $DR_ALPHAPILOT_DATA or ../shared/alphapilot)
//   --log CSV: 60 Hz log of the last race: state, reference, gate-estimate errors and uncertainties
//   --jobs N: races flown on N threads (default: all cores); results identical to --jobs 1
//   --csv FILE: one row per race: settings, outcome, gates, lap, per-gate times, the NEES per dof of the gate
//     estimates and of the ekf/vio pose; pandas-readable
//   --known-gates certain|perceived: diagnostic, not a race: the planner takes the true gate corners, certain
//     from the start or with perception's uncertainty; where the lap's time goes, docs/results.md
//   --quiet: no progress line with rate and ETA on stderr
//   --courses DIR: every course file (*.yaml) of the folder, each flown with every draw of --seeds (default
//     0:9) or every file of --gates-dir: one race (and one table row) per track and draw, in file order.
//   --bound-scale S: seeded draws within S x each gate's bound; perturbation files are checked against the
//     same S x bound (a file drawn within 1.5x the bounds needs --bound-scale 1.5).
#include <atomic>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <thread>

#include "race/race_runner.h"
#include "tool_args.h"

namespace fs = std::filesystem;
using namespace dr;
using namespace dr::tools;

[[noreturn]] void dr::tools::usage(const std::string& why) {
  std::cerr << "batch_racer: " << why << "\n"
            << "usage: batch_racer [--course FILE] [--seeds A:B | --seeds a,b,c | --gates-dir DIR] [--controller K] [--estimator M]\n"
            << "       [--profile FILE] [--perception FILE] [--config-dir DIR] [--pixel-noise PX] [--dropout P] [--mislabel P]\n"
            << "       [--jobs N] [--csv FILE] [--quiet] [--data DIR] [--out DIR] [--noise-seed N] [--bound-scale S] [--decimation K] [--max-time S] [--linger S] [--verbose] [--log CSV]\n"
            << "       [--known-gates certain|perceived]  (diagnostic: the planner takes the true gates, docs/results.md)\n";
  std::exit(2);
}

namespace {

// A race: a draw of the true gates on one of the courses flown.
struct RaceSpec : Draw {
  size_t course = 0;  // index into the courses flown
};

// A track's family: its name without the trailing _NNNN of the generator (scripts/generate_tracks.py).
std::string familyOf(const std::string& name) {
  const size_t u = name.rfind('_');
  const bool numbered = u != std::string::npos && u + 1 < name.size() &&
                        std::all_of(name.begin() + u + 1, name.end(), [](unsigned char c) { return std::isdigit(c); });
  return numbered ? name.substr(0, u) : name;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

// A CSV field: quoted when it holds a comma or a quote.
std::string csvField(const std::string& v) {
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

struct Options {
  std::string config_dir = repositoryRoot() + "/config", profile, perception_file, out_dir, controller = "geometric",
              estimator = "pose_differencing", log_csv, data_dir, csv, course_file, courses_dir;
  std::vector<Draw> races;
  double pixel_noise = -1, dropout = -1, mislabel = -1, max_time = 0, linger = 0;
  uint64_t noise_seed = 1;
  double bound_scale = 1.0;  // seeded draws within this multiple of each gate's bound
  int decimation = 4;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool progress = true, verbose = false;
  RaceStack::KnownGates known_gates = RaceStack::KnownGates::Off;
  std::string known_gates_name = "off";  // as given, for the console and the CSV
};

Options parseArguments(int argc, char** argv) {
  Options o;
  const std::map<std::string, std::string*> texts{
      {"--course", &o.course_file}, {"--courses", &o.courses_dir}, {"--controller", &o.controller},
      {"--estimator", &o.estimator}, {"--profile", &o.profile}, {"--perception", &o.perception_file},
      {"--config-dir", &o.config_dir}, {"--data", &o.data_dir}, {"--csv", &o.csv}, {"--out", &o.out_dir},
      {"--log", &o.log_csv}};
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (texts.count(a)) *texts.at(a) = next();
    else if (a == "--seeds") o.races = parseSeeds(next());
    else if (a == "--gates-dir") o.races = parseGatesDir(next());
    else if (a == "--jobs") o.jobs = static_cast<int>(number(a, next(), 1, 1024));
    else if (a == "--quiet") o.progress = false;
    else if (a == "--pixel-noise") o.pixel_noise = number(a, next(), 0.0, 100.0);
    else if (a == "--dropout") o.dropout = number(a, next(), 0.0, 1.0);
    else if (a == "--mislabel") o.mislabel = number(a, next(), 0.0, 1.0);
    else if (a == "--bound-scale") o.bound_scale = number(a, next(), 0.01, 100.0);
    else if (a == "--noise-seed") o.noise_seed = static_cast<uint64_t>(number(a, next(), 0.0, 9007199254740992.0));
    else if (a == "--decimation") o.decimation = static_cast<int>(number(a, next(), 1, 100));
    else if (a == "--max-time") o.max_time = number(a, next(), 0.0, 1e6);
    else if (a == "--linger") o.linger = number(a, next(), 0.0, 60.0);
    else if (a == "--verbose") o.verbose = true;
    else if (a == "--known-gates") {
      o.known_gates_name = next();
      if (o.known_gates_name != "certain" && o.known_gates_name != "perceived")
        usage("--known-gates '" + o.known_gates_name + "' is not certain or perceived");
      o.known_gates = o.known_gates_name == "certain" ? RaceStack::KnownGates::Certain : RaceStack::KnownGates::Perceived;
    } else usage(a == "--help" || a == "-h" ? "help" : "unknown argument " + a);
  }
  if (o.races.empty()) o.races = parseSeeds("0:9");
  if (!o.course_file.empty() && !o.courses_dir.empty()) usage("--course and --courses exclude each other");
  if (o.controller != "geometric" && o.controller != "small_angle") usage("--controller " + o.controller);
  if (o.estimator != "pose_differencing" && o.estimator != "ekf" && o.estimator != "vio") usage("--estimator " + o.estimator);
  return o;
}

// What is flown: the configuration (every file read strictly before the first race), the courses, the races.
struct Campaign {
  RaceConfig cfg;
  SimParams sim;
  std::vector<Course> courses;
  std::vector<RaceSpec> races;
};

Campaign prepare(const Options& o) {
  Campaign c{RaceConfig::defaults(o.config_dir), {}, {}, {}};
  if (!o.profile.empty()) c.cfg.profile = o.profile;
  if (!o.perception_file.empty()) c.cfg.perception_file = o.perception_file;
  c.cfg.controller = o.controller;
  c.cfg.estimator = o.estimator;
  c.cfg.control_decimation = o.decimation;
  loadConfig(c.cfg.profile, ConfigKind::Profile);
  loadConfig(c.cfg.controller_file, ConfigKind::Controller, c.cfg.vehicle);
  loadConfig(c.cfg.perception_file, ConfigKind::Perception);
  loadConfig(c.cfg.estimator_file, ConfigKind::Estimator, c.cfg.vehicle);
  c.sim = SimParams::fromYaml(loadConfig(c.cfg.vehicle, ConfigKind::Vehicle));
  if (o.pixel_noise >= 0) c.sim.camera.pixel_noise_std = o.pixel_noise;
  if (o.dropout >= 0) c.sim.camera.dropout_probability = o.dropout;
  if (o.mislabel >= 0) c.sim.camera.mislabel_probability = o.mislabel;
  if (o.courses_dir.empty())
    c.courses.push_back(Course::loadFile(o.course_file.empty() ? Course::defaultFile() : o.course_file, o.data_dir));
  else
    for (const fs::path& f : yamlFiles("--courses", o.courses_dir)) c.courses.push_back(Course::loadFile(f, o.data_dir));
  if (c.courses.empty()) usage("no course files (*.yaml) in " + o.courses_dir);
  for (size_t k = 0; k < c.courses.size(); ++k)  // every track with every draw
    for (const Draw& d : o.races) {
      c.races.push_back({d, k});
      if (!o.courses_dir.empty()) c.races.back().label = c.courses[k].challengeName() + " " + d.label;
    }
  return c;
}

// One race flown: its course (with the true gates of its draw), the result and the wall time.
struct Flown {
  explicit Flown(const Course& c) : course(c) {}
  Course course;
  std::optional<RaceRunResult> res;
  double wall = 0;
};

// Flies the races on o.jobs threads and hands them to `report` in race order (each race is independent: its own
// course copy, simulator and stack, seeded by its spec), so every output is the same for any --jobs.
void flyAll(const Campaign& c, const Options& o, const std::function<void(size_t, const Flown&)>& report) {
  std::vector<std::unique_ptr<Flown>> slots(c.races.size());
  std::mutex mu;
  std::condition_variable cv;
  std::atomic<size_t> next_race{0};
  std::string error;
  auto worker = [&]() {
    for (size_t i; (i = next_race++) < c.races.size();) {
      const RaceSpec& r = c.races[i];
      auto f = std::make_unique<Flown>(c.courses[r.course]);
      try {
        applyDraw(r, o.bound_scale, &f->course);
        const auto t0 = std::chrono::steady_clock::now();
        RaceRunOptions opt;
        opt.noise_seed = o.noise_seed + r.seed;
        opt.max_sim_time = o.max_time;
        opt.linger = o.linger;
        opt.verbose = o.verbose && o.jobs == 1;
        opt.known_gates = o.known_gates;
        opt.record = !o.log_csv.empty() && i + 1 == c.races.size();
        f->res.emplace(flyRace(c.sim, f->course, c.cfg, opt));
        f->wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mu);
        if (error.empty()) error = r.label + ": " + e.what();
        next_race = c.races.size();
      }
      std::lock_guard<std::mutex> lock(mu);
      slots[i] = std::move(f);
      cv.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < o.jobs; ++k) pool.emplace_back(worker);
  for (size_t i = 0; i < c.races.size(); ++i) {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return (slots[i] && slots[i]->res) || !error.empty(); });
    if (!error.empty()) break;
    std::unique_ptr<Flown> f = std::move(slots[i]);
    lock.unlock();
    report(i, *f);
  }
  for (auto& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
}

// Everything printed and written of a campaign: a line per race (and its CSV row, its results YAML, the last
// race's 60 Hz log), then the summary.
class Report {
 public:
  Report(const Options& o, const Campaign& c) : o_(o), c_(c), wall0_(std::chrono::steady_clock::now()) {
    if (!o.out_dir.empty()) fs::create_directories(o.out_dir);
    if (o.csv.empty()) return;
    table_ = std::fopen(o.csv.c_str(), "w");
    if (!table_) throw std::runtime_error(o.csv + ": cannot write");
    std::fprintf(table_, "race,kind,seed,file,noise_seed,controller,estimator,profile,perception,pixel_noise,dropout,"
                         "mislabel,outcome,gates_passed,gates_total,all_gates,lap_time,score,max_speed,mean_speed,"
                         "collision_with,end_time,gate_times,max_gate_error,wall_time,course,family,failure,"
                         "failure_gate,failure_role,failure_side,failure_speed,failure_tracking_error,"
                         "failure_gate_error,failure_gate_seen,known_gates,gate_nees,gate_nees_samples,pose_nees,pixel_std,drag_estimate,drag_planned\n");
  }
  ~Report() { if (table_) std::fclose(table_); }

  void header() const {
    if (c_.courses.size() == 1)
      std::printf("batch_racer: course '%s' (%zu gates a lap, %d laps), ", c_.courses[0].challengeName().c_str(),
                  static_cast<size_t>(c_.courses[0].gatesPerLap()), c_.courses[0].laps());
    else
      std::printf("batch_racer: %zu courses of %s, ", c_.courses.size(), o_.courses_dir.c_str());
    std::printf("%zu races on %d jobs, %s controller, %s estimator, profile %s, pixel noise %.2f px, dropout %.2f\n",
                c_.races.size(), o_.jobs, o_.controller.c_str(), o_.estimator.c_str(), c_.cfg.profile.c_str(),
                c_.sim.camera.pixel_noise_std, c_.sim.camera.dropout_probability);
    if (o_.known_gates != RaceStack::KnownGates::Off)
      std::printf("batch_racer: DIAGNOSTIC --known-gates %s: the planner is given the true gates%s\n",
                  o_.known_gates_name.c_str(),
                  o_.known_gates == RaceStack::KnownGates::Certain ? ", certain from the start"
                                                                   : ", with perception's uncertainty");
    std::fflush(stdout);
  }

  void add(size_t i, const Flown& f) {
    const RaceSpec& r = c_.races[i];
    count(f);
    line(i, f);
    if (o_.progress && (i + 1) % std::max<size_t>(1, c_.races.size() / 20) == 0 && i + 1 < c_.races.size()) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
      const double rate = (i + 1) / el;
      std::fprintf(stderr, "batch_racer: %zu/%zu races, %.1f races/min, ETA %.0f s\n", i + 1, c_.races.size(),
                   rate * 60.0, (c_.races.size() - i - 1) / rate);
    }
    if (table_) row(r, f);
    if (!o_.log_csv.empty() && i + 1 == c_.races.size()) writeLog(*f.res);
    if (!o_.out_dir.empty()) writeYaml(r, f);
  }

  // The summary; returns the exit status: 0 when every race completed, else 3.
  int summary() const {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    const size_t n_races = c_.races.size();
    std::vector<double> best = scores_;
    std::sort(best.rbegin(), best.rend());
    best.resize(std::min<size_t>(5, best.size()));
    const double leaderboard = best.empty() ? 0 : std::accumulate(best.begin(), best.end(), 0.0) / best.size();
    std::printf("\nsummary: %zu races: %d completed (%.1f %%; %d with every gate, FlightGoggles also counts a race whose "
                "last gate fired after a skipped one), %d collisions, %d timeouts, %d other\n",
                n_races, completed_, 100.0 * completed_ / n_races, all_gates_, collisions_, timeouts_, other_);
    if (o_.linger > 0)
      std::printf("after the finish (--linger %.1f s): %d races hit a gate or the ground, %d failed safe\n", o_.linger,
                  after_hit_, after_failsafe_);
    if (!laps_.empty())
      std::printf("lap time: min %.3f s, median %.3f s, max %.3f s (completed races)\n", percentile(laps_, 0),
                  percentile(laps_, 0.5), percentile(laps_, 1));
    std::printf("leaderboard score (mean of the best 5): %.3f\n", leaderboard);
    if (c_.courses.size() > 1)
      for (const auto& [name, fc] : families_) {
        std::string why;
        for (const auto& [k, n] : fc.failures) why += (why.empty() ? "; lost: " : ", ") + k + " " + std::to_string(n);
        std::printf("family %-10s %4d/%d with every gate (%.1f %%), median lap %.3f s%s\n", name.c_str(), fc.all_gates,
                    fc.races, 100.0 * fc.all_gates / fc.races, percentile(fc.laps, 0.5), why.c_str());
      }
    if (!pass_errors_.empty())
      std::printf("gate estimate error when the gate is passed: median %.3f m, p95 %.3f m, max %.3f m (%zu passes)\n",
                  percentile(pass_errors_, 0.5), percentile(pass_errors_, 0.95), percentile(pass_errors_, 1.0),
                  pass_errors_.size());
    if (est_.samples > 0) {
      const double n = static_cast<double>(est_.samples);
      std::printf("estimator vs truth (%ld samples at 60 Hz, armed): RMSE position %.3f m (per race: median %.3f, max %.3f), "
                  "velocity %.3f m/s, attitude %.2f deg; max position error %.3f m\n",
                  est_.samples, std::sqrt(est_.sq_error[0] / n), percentile(race_rmse_, 0.5), percentile(race_rmse_, 1.0),
                  std::sqrt(est_.sq_error[1] / n), std::sqrt(est_.sq_error[2] / n) * 180.0 / M_PI, est_.max_position_error);
      std::printf("NEES per degree of freedom (1 = consistent): position %.2f, velocity %.2f, attitude %.2f, all 9 %.2f\n",
                  est_.nees[0].perDof(), est_.nees[1].perDof(), est_.nees[2].perDof(), est_.nees[3].perDof());
    }
    if (gate_nees_.samples > 0)
      std::printf("gate estimate NEES per degree of freedom (centre, 3 dof; 1 = consistent): %.3f over %ld updates; "
                  "%.1f %% above the chi2 99 %% quantile, %.1f %% below its 1 %% quantile (1 %% each when consistent)\n",
                  gate_nees_.perDof(), gate_nees_.samples, 100.0 * gate_nees_.fractionAbove(),
                  100.0 * gate_nees_.fractionBelow());
    if (!drags_.empty())
      std::printf("drag estimated in flight at the end of a race: median %.4f 1/m (min %.4f, max %.4f)\n",
                  percentile(drags_, 0.5), percentile(drags_, 0), percentile(drags_, 1));
    std::printf("beacon pixel noise used at the end of a race: median %.3g px (min %.3g, max %.3g)\n",
                percentile(pixel_stds_, 0.5), percentile(pixel_stds_, 0), percentile(pixel_stds_, 1));
    std::printf("wall time %.1f s: %.1f races per minute on %d jobs\n", wall, n_races / wall * 60.0, o_.jobs);
    return completed_ == static_cast<int>(n_races) ? 0 : 3;
  }

 private:
  void count(const Flown& f) {
    const RaceRunResult& res = *f.res;
    const Referee& ref = res.referee;
    if (ref.outcome() == Referee::Outcome::Completed) {
      ++completed_;
      if (ref.gatesPassed() == static_cast<int>(ref.gates().size())) ++all_gates_;
      laps_.push_back(ref.lapTime());
    } else {
      const Referee::Outcome out = ref.outcome();
      ++(out == Referee::Outcome::Collision ? collisions_ : out == Referee::Outcome::Timeout ? timeouts_ : other_);
    }
    after_hit_ += !res.after_finish.empty();
    after_failsafe_ += res.failsafe_after_finish;
    scores_.push_back(ref.score());
    FamilyCount& fc = families_[familyOf(f.course.challengeName())];
    ++fc.races;
    const auto& fl = res.failure;
    if (fl.kind.empty()) {
      ++fc.all_gates;
      fc.laps.push_back(ref.lapTime());
    } else {
      ++fc.failures[fl.kind + (fl.kind == "collision" ? " " + (fl.role.empty() ? "" : fl.role + " ") + fl.side : "")];
    }
    for (const auto& e : res.gates)
      if (std::isfinite(e.error_at_pass)) pass_errors_.push_back(e.error_at_pass);
    gate_nees_.add(res.gate_nees);
    pixel_stds_.push_back(res.pixel_std);
    if (std::isfinite(res.drag_estimate)) drags_.push_back(res.drag_estimate);
    const auto& e = res.estimation;
    if (e.samples > 0) race_rmse_.push_back(std::sqrt(e.sq_error[0] / e.samples));
    est_.samples += e.samples;
    est_.sq_error += e.sq_error;
    for (int k = 0; k < 4; ++k) est_.nees[k].add(e.nees[k]);
    est_.max_position_error = std::max(est_.max_position_error, e.max_position_error);
  }

  void line(size_t i, const Flown& f) const {
    const RaceRunResult& res = *f.res;
    const Referee& ref = res.referee;
    std::printf("[%3zu/%zu] %-22s %-10s %2d/%zu gates  lap %7.3f s  score %7.3f  vmax %5.2f m/s  gate err %.2f m  (%.2f s wall)%s%s\n",
                i + 1, c_.races.size(), c_.races[i].label.c_str(), Referee::outcomeName(ref.outcome()).c_str(),
                ref.gatesPassed(), ref.gates().size(), ref.outcome() == Referee::Outcome::Completed ? ref.lapTime() : 0.0,
                ref.score(), ref.maxSpeed(), res.maxGateError, f.wall, res.failure.kind.empty() ? "" : ": ",
                res.failure.summary().c_str());
    if (o_.verbose)
      for (const auto& e : res.gates)
        std::printf("    %-7s accepted %4u rejected %4u  error at the pass %.3f m, at the end %.3f m\n", e.name.c_str(),
                    e.accepted, e.rejected, e.error_at_pass, e.error);
    std::fflush(stdout);
  }

  void row(const RaceSpec& r, const Flown& f) const {
    const RaceRunResult& res = *f.res;
    const Referee& ref = res.referee;
    std::string times;
    for (const auto& g : ref.gates()) times += (times.empty() ? "" : ";") + (g.passed ? fmt(g.time) : std::string("nan"));
    const auto& fl = res.failure;
    const std::string& cname = f.course.challengeName();
    const SimParams& sp = c_.sim;
    std::fprintf(table_, "%s,%s,%llu,%s,%llu,%s,%s,%s,%s,%g,%g,%g,%s,%d,%zu,%d,%.6f,%.6f,%.4f,%.4f,%s,%.6f,%s,%.4f,%.3f,"
                         "%s,%s,%s,%s,%s,%s,%.3f,%.3f,%.3f,%d,%s,%.4g,%ld,%.4g,%.4g,%.5f,%.5f\n",
                 csvField(r.label).c_str(), r.kind.c_str(), static_cast<unsigned long long>(r.seed),
                 csvField(r.file).c_str(), static_cast<unsigned long long>(o_.noise_seed + r.seed), o_.controller.c_str(),
                 o_.estimator.c_str(), csvField(c_.cfg.profile).c_str(), csvField(c_.cfg.perception_file).c_str(),
                 sp.camera.pixel_noise_std, sp.camera.dropout_probability, sp.camera.mislabel_probability,
                 Referee::outcomeName(ref.outcome()).c_str(), ref.gatesPassed(), ref.gates().size(),
                 ref.gatesPassed() == static_cast<int>(ref.gates().size()) ? 1 : 0,
                 ref.outcome() == Referee::Outcome::Completed ? ref.lapTime() : NAN, ref.score(), ref.maxSpeed(),
                 ref.meanSpeed(), csvField(ref.collisionWith()).c_str(), ref.raceTime(), times.c_str(), res.maxGateError,
                 f.wall, csvField(cname).c_str(), csvField(familyOf(cname)).c_str(), fl.kind.c_str(),
                 csvField(fl.gate).c_str(), fl.role.c_str(), fl.side.c_str(), fl.speed, fl.tracking_error, fl.gate_error,
                 fl.gate_seen ? 1 : 0, o_.known_gates_name.c_str(), res.gate_nees.perDof(), res.gate_nees.samples,
                 res.estimation.nees[3].perDof(), res.pixel_std, res.drag_estimate, res.drag_planned);
    std::fflush(table_);
  }

  // The last race's 60 Hz log: state, reference, the estimator's error and std (ekf / vio: truth - estimate of
  // position m, velocity m/s, attitude rad), and each gate estimate's error and perception's uncertainty.
  void writeLog(const RaceRunResult& res) const {
    FILE* f = std::fopen(o_.log_csv.c_str(), "w");
    if (!f) throw std::runtime_error(o_.log_csv + ": cannot write");
    std::fprintf(f, "t,x,y,z,speed,ref_x,ref_y,ref_z,yaw,ref_yaw");
    for (const char* k : {"e_", "s_"})
      for (const char* q : {"px", "py", "pz", "vx", "vy", "vz", "rx", "ry", "rz"}) std::fprintf(f, ",%s%s", k, q);
    for (const auto& g : res.gates) std::fprintf(f, ",err_%s", g.name.c_str());
    for (const auto& g : res.gates) std::fprintf(f, ",std_%s", g.name.c_str());
    std::fprintf(f, "\n");
    for (const auto& l : res.log) {
      std::fprintf(f, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", l.t, l.p.x(), l.p.y(), l.p.z(), l.v.norm(),
                   l.ref_p.x(), l.ref_p.y(), l.ref_p.z(), l.yaw, l.ref_yaw);
      for (int k = 0; k < 9; ++k) std::fprintf(f, ",%.5f", l.est_error[k]);
      for (int k = 0; k < 9; ++k) std::fprintf(f, ",%.5f", l.est_std[k]);
      for (double e : l.gate_error) std::fprintf(f, ",%.4f", e);
      for (double e : l.gate_std) std::fprintf(f, ",%.4f", e);
      std::fprintf(f, "\n");
    }
    std::fclose(f);
  }

  void writeYaml(const RaceSpec& r, const Flown& f) const {
    std::string name = r.kind == "seed" ? "seed_" + std::to_string(r.seed) : fs::path(r.file).stem().string();
    if (c_.courses.size() > 1) name = f.course.challengeName() + "_" + name;
    const std::string path = o_.out_dir + "/" + name + ".yaml";
    FILE* y = std::fopen(path.c_str(), "w");
    if (!y) throw std::runtime_error(path + ": cannot write");
    std::fprintf(y, "race: '%s'\ncontroller: %s\nestimator: %s\n%s", r.label.c_str(), o_.controller.c_str(),
                 o_.estimator.c_str(), f.res->referee.resultsYaml().c_str());
    std::fclose(y);
  }

  const Options& o_;
  const Campaign& c_;
  std::chrono::steady_clock::time_point wall0_;
  FILE* table_ = nullptr;
  std::vector<double> laps_, scores_, pass_errors_, pixel_stds_, drags_;
  std::vector<double> race_rmse_;  // position RMSE per race
  RaceRunResult::EstimationReport est_;
  NeesSum gate_nees_;
  int completed_ = 0, all_gates_ = 0, collisions_ = 0, timeouts_ = 0, other_ = 0, after_hit_ = 0, after_failsafe_ = 0;
  struct FamilyCount {
    int races = 0, all_gates = 0;
    std::vector<double> laps;
    std::map<std::string, int> failures;  // kind (collision: split-S role and bar) -> races
  };
  std::map<std::string, FamilyCount> families_;
};

}  // namespace

int main(int argc, char** argv) {
  const Options o = parseArguments(argc, argv);
  try {
    const Campaign c = prepare(o);
    Report report(o, c);
    report.header();
    flyAll(c, o, [&](size_t i, const Flown& f) { report.add(i, f); });
    return report.summary();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "batch_racer: %s\n", e.what());
    return 1;
  }
}
