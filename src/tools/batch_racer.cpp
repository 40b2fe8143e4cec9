// Headless batch racer: flies N races with the same core modules, config files and rates as the
// ROS node graph (race/race_runner), prints progress and a summary, writes one results YAML each.
//
//   batch_racer [--seeds 0:99 | --seeds 0,4,7 | --gates-dir DIR] [--course FILE | --courses DIR]
//               [--controller geometric|small_angle]
//               [--estimator pose_differencing|ekf|vio] [--profile config/planner.yaml] [--config-dir config]
//               [--perception config/perception.yaml]
//               [--pixel-noise PX] [--dropout P] [--mislabel P] [--out DIR] [--noise-seed N] [--bound-scale S]
//               [--data DIR]  (FlightGoggles' AlphaPilot files; default $DR_ALPHAPILOT_DATA or ../shared/alphapilot)
//               [--log race.csv]  (60 Hz log of the last race: state, reference, gate-estimate errors and uncertainties)
//               [--jobs N]  (races flown on N threads, default: all cores; results identical to --jobs 1)
//               [--csv FILE]  (one row per race: settings, outcome, gates, lap, per-gate times, the NEES per dof of the
//               gate estimates and of the ekf/vio pose; pandas-readable)
//               [--known-gates certain|perceived]  (diagnostic, not a race: the planner takes the true gate corners,
//               certain from the start or with perception's uncertainty; where the lap's time goes, docs/results.md)
//               [--quiet]  (no progress line with rate and ETA on stderr)
// --courses DIR: every course file (*.yaml) of the folder, each flown with every draw of --seeds (default
// 0:9) or every file of --gates-dir: one race (and one table row) per track and draw, in file order.
// --bound-scale S: seeded draws within S x each gate's bound; perturbation files are checked against the
// same S x bound (a file drawn within 1.5x the bounds needs --bound-scale 1.5).
#include <algorithm>
#include <cctype>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "race/race_runner.h"

namespace fs = std::filesystem;
using namespace dr;

namespace {

struct RaceSpec {
  std::string label;  // "seed 3" or a file name (with the track's name first for --courses)
  std::string kind;   // seed | locations | perturbation
  uint64_t seed = 0;
  std::string file;
  size_t course = 0;  // index into the courses flown
};

// A track's family: its name without the trailing _NNNN of the generator (scripts/generate_tracks.py).
std::string familyOf(const std::string& name) {
  const size_t u = name.rfind('_');
  if (u == std::string::npos || u + 1 >= name.size()) return name;
  for (size_t k = u + 1; k < name.size(); ++k)
    if (!std::isdigit(static_cast<unsigned char>(name[k]))) return name;
  return name.substr(0, u);
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "batch_racer: " << why << "\n"
            << "usage: batch_racer [--course FILE] [--seeds A:B | --seeds a,b,c | --gates-dir DIR] [--controller K] [--estimator M]\n"
            << "       [--profile FILE] [--perception FILE] [--config-dir DIR] [--pixel-noise PX] [--dropout P] [--mislabel P]\n"
            << "       [--jobs N] [--csv FILE] [--quiet] [--data DIR] [--out DIR] [--noise-seed N] [--bound-scale S] [--decimation K] [--max-time S] [--verbose] [--log CSV]\n"
            << "       [--known-gates certain|perceived]  (diagnostic: the planner takes the true gates, docs/results.md)\n";
  std::exit(2);
}

// A flag's number: the whole text must be a finite number within [lo, hi] (the range the YAML path checks).
double number(const std::string& flag, const std::string& text, double lo, double hi) {
  size_t used = 0;
  double v = NAN;
  try {
    v = std::stod(text, &used);
  } catch (const std::logic_error&) {
  }
  if (used != text.size() || !std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << flag << " '" << text << "' is not a number within [" << lo << ", " << hi << "]";
    usage(s.str());
  }
  return v;
}

std::vector<RaceSpec> parseSeeds(const std::string& s) {
  std::vector<RaceSpec> out;
  auto add = [&](long v) {
    if (v < 0) usage("seeds must be >= 0");
    out.push_back({"seed " + std::to_string(v), "seed", static_cast<uint64_t>(v), ""});
  };
  try {
    auto colon = s.find(':');
    if (colon != std::string::npos) {
      long a = std::stol(s.substr(0, colon)), b = std::stol(s.substr(colon + 1));
      if (b < a) usage("seed range " + s + " is empty");
      for (long v = a; v <= b; ++v) add(v);
    } else {
      size_t start = 0;
      while (start <= s.size()) {
        size_t comma = s.find(',', start);
        add(std::stol(s.substr(start, comma - start)));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    }
  } catch (const std::logic_error&) {
    usage("--seeds '" + s + "' is not A:B or a,b,c");
  }
  return out;
}

// The course files of a folder (*.yaml), sorted.
std::vector<std::string> courseFiles(const std::string& dir) {
  if (!fs::is_directory(dir)) usage("--courses " + dir + " is not a folder");
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  if (out.empty()) usage("no course files (*.yaml) in " + dir);
  return out;
}

std::vector<RaceSpec> parseDir(const std::string& dir) {
  std::vector<RaceSpec> out;
  if (!fs::is_directory(dir)) usage("--gates-dir " + dir + " is not a folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  // A folder of official draws has both kinds for each K: fly the true corners (gate_locations).
  bool has_locations = std::any_of(files.begin(), files.end(), [](const fs::path& p) {
    return p.filename().string().rfind("gate_locations", 0) == 0;
  });
  for (const auto& p : files) {
    const std::string name = p.filename().string();
    if (p.extension() != ".yaml") continue;
    if (name.rfind("gate_locations", 0) == 0) out.push_back({name, "locations", 0, p.string()});
    else if (!has_locations && name.rfind("perturbed_gates", 0) == 0) out.push_back({name, "perturbation", 0, p.string()});
  }
  if (out.empty()) usage("no gate_locations_*.yaml or perturbed_gates_*.yaml in " + dir);
  return out;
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

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  double idx = q * (v.size() - 1);
  size_t lo = static_cast<size_t>(idx);
  size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - lo) * (v[hi] - v[lo]);
}

}  // namespace

int main(int argc, char** argv) {
  std::string perception_file;
  std::string config_dir = repositoryRoot() + "/config", profile, out_dir, controller = "geometric", estimator = "pose_differencing";
  std::vector<RaceSpec> races;
  double pixel_noise = -1, dropout = -1, mislabel = -1;
  uint64_t noise_seed = 1;
  double bound_scale = 1.0;  // --bound-scale: seeded draws within this multiple of each gate's bound
  int decimation = 4;
  double max_time = 0;
  std::string log_csv, data_dir, csv, course_file, courses_dir;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool progress = true;
  bool verbose = false;
  RaceStack::KnownGates known_gates = RaceStack::KnownGates::Off;
  std::string known_gates_name = "off";  // as given, for the console and the CSV
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--seeds") races = parseSeeds(next());
      else if (a == "--gates-dir") races = parseDir(next());
      else if (a == "--course") course_file = next();
      else if (a == "--courses") courses_dir = next();
      else if (a == "--controller") controller = next();
      else if (a == "--estimator") estimator = next();
      else if (a == "--profile") profile = next();
      else if (a == "--perception") perception_file = next();
      else if (a == "--config-dir") config_dir = next();
      else if (a == "--data") data_dir = next();
      else if (a == "--jobs") jobs = static_cast<int>(number(a, next(), 1, 1024));
      else if (a == "--csv") csv = next();
      else if (a == "--quiet") progress = false;
      else if (a == "--pixel-noise") pixel_noise = number(a, next(), 0.0, 100.0);
      else if (a == "--dropout") dropout = number(a, next(), 0.0, 1.0);
      else if (a == "--mislabel") mislabel = number(a, next(), 0.0, 1.0);
      else if (a == "--out") out_dir = next();
      else if (a == "--bound-scale") bound_scale = number(a, next(), 0.01, 100.0);
      else if (a == "--noise-seed") noise_seed = static_cast<uint64_t>(number(a, next(), 0.0, 9007199254740992.0));
      else if (a == "--decimation") decimation = static_cast<int>(number(a, next(), 1, 100));
      else if (a == "--max-time") max_time = number(a, next(), 0.0, 1e6);
      else if (a == "--verbose") verbose = true;
      else if (a == "--known-gates") {
        const std::string m = next();
        if (m != "certain" && m != "perceived") usage("--known-gates '" + m + "' is not certain or perceived");
        known_gates = m == "certain" ? RaceStack::KnownGates::Certain : RaceStack::KnownGates::Perceived;
        known_gates_name = m;
      }
      else if (a == "--log") log_csv = next();
      else if (a == "--help" || a == "-h") usage("help");
      else usage("unknown argument " + a);
    } catch (const std::logic_error&) {
      usage("bad value for " + a);
    }
  }
  if (races.empty()) races = parseSeeds("0:9");
  if (!course_file.empty() && !courses_dir.empty()) usage("--course and --courses exclude each other");
  if (jobs < 1 || jobs > 1024) usage("--jobs " + std::to_string(jobs) + " is not within 1..1024");
  if (controller != "geometric" && controller != "small_angle") usage("--controller " + controller);
  if (estimator != "pose_differencing" && estimator != "ekf" && estimator != "vio") usage("--estimator " + estimator);

  try {
    RaceConfig cfg = RaceConfig::defaults(config_dir);
    if (!profile.empty()) cfg.planner_file = profile;
    if (!perception_file.empty()) cfg.perception_file = perception_file;
    cfg.controller = controller;
    cfg.estimator = estimator;
    cfg.control_decimation = decimation;
    SimParams sp = SimParams::fromYaml(YamlFile::load(cfg.vehicle));
    if (pixel_noise >= 0) sp.camera.pixel_noise_std = pixel_noise;
    if (dropout >= 0) sp.camera.dropout_probability = dropout;
    if (mislabel >= 0) sp.camera.mislabel_probability = mislabel;
    std::vector<Course> courses;
    if (courses_dir.empty()) {
      courses.push_back(Course::loadFile(course_file.empty() ? Course::defaultFile() : course_file, data_dir));
    } else {  // every track with every draw
      for (const std::string& f : courseFiles(courses_dir)) courses.push_back(Course::loadFile(f, data_dir));
      std::vector<RaceSpec> draws;
      draws.swap(races);
      for (size_t c = 0; c < courses.size(); ++c)
        for (RaceSpec r : draws) {
          r.course = c;
          r.label = courses[c].challengeName() + " " + r.label;
          races.push_back(r);
        }
    }
    if (!out_dir.empty()) fs::create_directories(out_dir);

    if (courses.size() == 1)
      std::printf("batch_racer: course '%s' (%zu gates a lap, %d laps), ", courses[0].challengeName().c_str(),
                  static_cast<size_t>(courses[0].gatesPerLap()), courses[0].laps());
    else
      std::printf("batch_racer: %zu courses of %s, ", courses.size(), courses_dir.c_str());
    std::printf("%zu races on %d jobs, %s controller, %s estimator, profile %s, pixel noise %.2f px, "
                "dropout %.2f\n",
                races.size(), jobs, controller.c_str(), estimator.c_str(), cfg.planner_file.c_str(),
                sp.camera.pixel_noise_std, sp.camera.dropout_probability);
    if (known_gates != RaceStack::KnownGates::Off)
      std::printf("batch_racer: DIAGNOSTIC --known-gates %s: the planner is given the true gates%s\n",
                  known_gates_name.c_str(),
                  known_gates == RaceStack::KnownGates::Certain ? ", certain from the start"
                                                                : ", with perception's uncertainty");
    std::fflush(stdout);
    // Each race is independent (its own course copy, simulator and stack, seeded by its spec), so the
    // races are flown on `jobs` threads and reported in race order: the output, the table and the
    // summary are the same for any --jobs.
    struct Slot {
      explicit Slot(const Course& c) : course(c) {}
      std::optional<RaceRunResult> res;
      Course course;
      double wall = 0;
      bool done = false;
    };
    std::vector<std::unique_ptr<Slot>> slots(races.size());
    std::mutex mu;
    std::condition_variable cv;
    std::atomic<size_t> next_race{0};
    std::string worker_error;
    auto worker = [&]() {
      for (size_t i; (i = next_race++) < races.size();) {
        auto slot = std::make_unique<Slot>(courses[races[i].course]);
        try {
          const RaceSpec& r = races[i];
          if (r.kind == "seed") slot->course.setTrueFromSeed(r.seed, bound_scale);
          else if (r.kind == "locations") slot->course.setTrueFromLocations(r.file);
          else slot->course.setTrueFromPerturbation(r.file, bound_scale);
          auto t0 = std::chrono::steady_clock::now();
          RaceRunOptions opt;
          opt.noise_seed = noise_seed + r.seed;
          opt.max_sim_time = max_time;
          opt.verbose = verbose && jobs == 1;
          opt.known_gates = known_gates;
          opt.record = !log_csv.empty() && i + 1 == races.size();
          slot->res.emplace(flyRace(sp, slot->course, cfg, opt));
          slot->wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (worker_error.empty()) worker_error = races[i].label + ": " + e.what();
          next_race = races.size();
        }
        std::lock_guard<std::mutex> lock(mu);
        slot->done = slot->res.has_value();
        slots[i] = std::move(slot);
        cv.notify_all();
      }
    };
    auto wall0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (int k = 0; k < jobs; ++k) pool.emplace_back(worker);

    FILE* table = nullptr;
    if (!csv.empty()) {
      table = std::fopen(csv.c_str(), "w");
      if (!table) throw std::runtime_error(csv + ": cannot write");
      std::fprintf(table, "race,kind,seed,file,noise_seed,controller,estimator,profile,perception,pixel_noise,dropout,"
                          "mislabel,outcome,gates_passed,gates_total,all_gates,lap_time,score,max_speed,mean_speed,"
                          "collision_with,end_time,gate_times,max_gate_error,wall_time,course,family,failure,"
                          "failure_gate,failure_role,failure_side,failure_speed,failure_tracking_error,"
                          "failure_gate_error,failure_gate_seen,known_gates,gate_nees,gate_nees_samples,pose_nees,pixel_std\n");
    }
    std::vector<double> laps, scores, pass_errors;
    RaceRunResult::EstimationReport est;
    NeesSum gate_nees;
    std::vector<double> pixel_stds;
    std::vector<double> race_rmse;  // position RMSE per race
    int completed = 0, all_gates = 0, collisions = 0, timeouts = 0, other = 0;
    struct FamilyCount {
      int races = 0, all_gates = 0;
      std::vector<double> laps;
      std::map<std::string, int> failures;  // kind (collision: split-S role and bar) -> races
    };
    std::map<std::string, FamilyCount> families;
    for (size_t i = 0; i < races.size(); ++i) {
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return (slots[i] && slots[i]->done) || !worker_error.empty(); });
      if (!worker_error.empty()) {
        lock.unlock();
        for (auto& t : pool) t.join();
        throw std::runtime_error(worker_error);
      }
      std::unique_ptr<Slot> slot = std::move(slots[i]);
      lock.unlock();
      const RaceSpec& r = races[i];
      const RaceRunResult& res = *slot->res;
      const Referee& ref = res.referee;
      std::string outcome = Referee::outcomeName(ref.outcome());
      const bool every_gate = ref.gatesPassed() == static_cast<int>(ref.gates().size());
      if (ref.outcome() == Referee::Outcome::Completed) {
        ++completed;
        if (every_gate) ++all_gates;
        laps.push_back(ref.lapTime());
      } else if (ref.outcome() == Referee::Outcome::Collision) {
        ++collisions;
      } else if (ref.outcome() == Referee::Outcome::Timeout) {
        ++timeouts;
      } else {
        ++other;
      }
      scores.push_back(ref.score());
      {
        FamilyCount& fc = families[familyOf(slot->course.challengeName())];
        ++fc.races;
        if (res.failure.kind.empty()) {
          ++fc.all_gates;
          fc.laps.push_back(ref.lapTime());
        } else {
          const auto& f = res.failure;
          ++fc.failures[f.kind + (f.kind == "collision" ? " " + (f.role.empty() ? "" : f.role + " ") + f.side : "")];
        }
      }
      for (const auto& e : res.gates)
        if (std::isfinite(e.error_at_pass)) pass_errors.push_back(e.error_at_pass);
      gate_nees.add(res.gate_nees);
      pixel_stds.push_back(res.pixel_std);
      {
        const auto& r = res.estimation;
        if (r.samples > 0) race_rmse.push_back(std::sqrt(r.sq_error[0] / r.samples));
        est.samples += r.samples;
        est.sq_error += r.sq_error;
        for (int k = 0; k < 4; ++k) est.nees[k].add(r.nees[k]);
        est.max_position_error = std::max(est.max_position_error, r.max_position_error);
      }
      std::printf("[%3zu/%zu] %-22s %-10s %2d/%zu gates  lap %7.3f s  score %7.3f  vmax %5.2f m/s  gate err %.2f m  (%.2f s wall)%s%s\n",
                  i + 1, races.size(), r.label.c_str(), outcome.c_str(), ref.gatesPassed(), ref.gates().size(),
                  ref.outcome() == Referee::Outcome::Completed ? ref.lapTime() : 0.0, ref.score(), ref.maxSpeed(),
                  res.maxGateError, slot->wall, res.failure.kind.empty() ? "" : ": ",
                  res.failure.summary().c_str());
      if (verbose)
        for (const auto& e : res.gates)
          std::printf("    %-7s accepted %4u rejected %4u  error at the pass %.3f m, at the end %.3f m\n", e.name.c_str(),
                      e.accepted, e.rejected, e.error_at_pass, e.error);
      std::fflush(stdout);
      if (progress && (i + 1) % std::max<size_t>(1, races.size() / 20) == 0 && i + 1 < races.size()) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        const double rate = (i + 1) / el;
        std::fprintf(stderr, "batch_racer: %zu/%zu races, %.1f races/min, ETA %.0f s\n", i + 1, races.size(),
                     rate * 60.0, (races.size() - i - 1) / rate);
      }
      if (table) {
        std::string times;
        for (const auto& g : ref.gates()) times += (times.empty() ? "" : ";") + (g.passed ? fmt(g.time) : std::string("nan"));
        const auto& fl = res.failure;
        const std::string& cname = slot->course.challengeName();
        std::fprintf(table, "%s,%s,%llu,%s,%llu,%s,%s,%s,%s,%g,%g,%g,%s,%d,%zu,%d,%.6f,%.6f,%.4f,%.4f,%s,%.6f,%s,%.4f,%.3f,"
                            "%s,%s,%s,%s,%s,%s,%.3f,%.3f,%.3f,%d,%s,%.4g,%ld,%.4g,%.4g\n",
                     csvField(r.label).c_str(), r.kind.c_str(), static_cast<unsigned long long>(r.seed),
                     csvField(r.file).c_str(), static_cast<unsigned long long>(noise_seed + r.seed),
                     controller.c_str(), estimator.c_str(), csvField(cfg.planner_file).c_str(),
                     csvField(cfg.perception_file).c_str(), sp.camera.pixel_noise_std, sp.camera.dropout_probability,
                     sp.camera.mislabel_probability, outcome.c_str(), ref.gatesPassed(), ref.gates().size(),
                     every_gate ? 1 : 0, ref.outcome() == Referee::Outcome::Completed ? ref.lapTime() : NAN,
                     ref.score(), ref.maxSpeed(), ref.meanSpeed(), csvField(ref.collisionWith()).c_str(),
                     ref.raceTime(), times.c_str(), res.maxGateError, slot->wall, csvField(cname).c_str(),
                     csvField(familyOf(cname)).c_str(), fl.kind.c_str(), csvField(fl.gate).c_str(), fl.role.c_str(),
                     fl.side.c_str(), fl.speed, fl.tracking_error, fl.gate_error, fl.gate_seen ? 1 : 0,
                     known_gates_name.c_str(), res.gate_nees.perDof(), res.gate_nees.samples,
                     res.estimation.nees[3].perDof(), res.pixel_std);
        std::fflush(table);
      }
      if (!log_csv.empty() && i + 1 == races.size()) {  // 60 Hz log of the last race: state, reference, gate errors and std
        FILE* f = std::fopen(log_csv.c_str(), "w");
        if (!f) throw std::runtime_error(log_csv + ": cannot write");
        std::fprintf(f, "t,x,y,z,speed,ref_x,ref_y,ref_z,yaw,ref_yaw");
        // ekf / vio: truth - estimate (position m, velocity m/s, attitude rad) and the estimator's std of each
        for (const char* k : {"e_", "s_"})
          for (const char* q : {"px", "py", "pz", "vx", "vy", "vz", "rx", "ry", "rz"}) std::fprintf(f, ",%s%s", k, q);
        for (const auto& g : res.gates) std::fprintf(f, ",err_%s", g.name.c_str());  // one per gate (estimates)
        for (const auto& g : res.gates) std::fprintf(f, ",std_%s", g.name.c_str());  // perception's uncertainty
        std::fprintf(f, "\n");
        for (const auto& l : res.log) {
          std::fprintf(f, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", l.t, l.p.x(), l.p.y(), l.p.z(),
                       l.v.norm(), l.ref_p.x(), l.ref_p.y(), l.ref_p.z(), l.yaw, l.ref_yaw);
          for (int k = 0; k < 9; ++k) std::fprintf(f, ",%.5f", l.est_error[k]);
          for (int k = 0; k < 9; ++k) std::fprintf(f, ",%.5f", l.est_std[k]);
          for (double e : l.gate_error) std::fprintf(f, ",%.4f", e);
          for (double e : l.gate_std) std::fprintf(f, ",%.4f", e);
          std::fprintf(f, "\n");
        }
        std::fclose(f);
      }
      if (!out_dir.empty()) {
        std::string name = r.kind == "seed" ? "seed_" + std::to_string(r.seed) : fs::path(r.file).stem().string();
        if (courses.size() > 1) name = slot->course.challengeName() + "_" + name;
        std::string path = out_dir + "/" + name + ".yaml";
        FILE* f = std::fopen(path.c_str(), "w");
        if (!f) throw std::runtime_error(path + ": cannot write");
        std::fprintf(f, "race: '%s'\ncontroller: %s\nestimator: %s\n%s", r.label.c_str(), controller.c_str(),
                     estimator.c_str(), ref.resultsYaml().c_str());
        std::fclose(f);
      }
    }
    for (auto& t : pool) t.join();
    if (table) std::fclose(table);
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::vector<double> best = scores;
    std::sort(best.rbegin(), best.rend());
    best.resize(std::min<size_t>(5, best.size()));
    double leaderboard = best.empty() ? 0 : std::accumulate(best.begin(), best.end(), 0.0) / best.size();
    std::printf("\nsummary: %zu races: %d completed (%.1f %%; %d with every gate, FlightGoggles also counts a race whose "
                "last gate fired after a skipped one), %d collisions, %d timeouts, %d other\n",
                races.size(), completed, 100.0 * completed / races.size(), all_gates, collisions, timeouts, other);
    if (!laps.empty())
      std::printf("lap time: min %.3f s, median %.3f s, max %.3f s (completed races)\n", percentile(laps, 0),
                  percentile(laps, 0.5), percentile(laps, 1));
    std::printf("leaderboard score (mean of the best 5): %.3f\n", leaderboard);
    if (courses.size() > 1)
      for (const auto& [name, fc] : families) {
        std::string why;
        for (const auto& [k, n] : fc.failures) why += (why.empty() ? "; lost: " : ", ") + k + " " + std::to_string(n);
        std::printf("family %-10s %4d/%d with every gate (%.1f %%), median lap %.3f s%s\n", name.c_str(), fc.all_gates,
                    fc.races, 100.0 * fc.all_gates / fc.races, percentile(fc.laps, 0.5), why.c_str());
      }
    if (!pass_errors.empty())
      std::printf("gate estimate error when the gate is passed: median %.3f m, p95 %.3f m, max %.3f m (%zu passes)\n",
                  percentile(pass_errors, 0.5), percentile(pass_errors, 0.95), percentile(pass_errors, 1.0),
                  pass_errors.size());
    if (est.samples > 0) {
      const double n = static_cast<double>(est.samples);
      std::printf("estimator vs truth (%ld samples at 60 Hz, armed): RMSE position %.3f m (per race: median %.3f, max %.3f), "
                  "velocity %.3f m/s, attitude %.2f deg; max position error %.3f m\n",
                  est.samples, std::sqrt(est.sq_error[0] / n), percentile(race_rmse, 0.5), percentile(race_rmse, 1.0),
                  std::sqrt(est.sq_error[1] / n), std::sqrt(est.sq_error[2] / n) * 180.0 / M_PI, est.max_position_error);
      std::printf("NEES per degree of freedom (1 = consistent): position %.2f, velocity %.2f, attitude %.2f, all 9 %.2f\n",
                  est.nees[0].perDof(), est.nees[1].perDof(), est.nees[2].perDof(), est.nees[3].perDof());
    }
    if (gate_nees.samples > 0)
      std::printf("gate estimate NEES per degree of freedom (centre, 3 dof; 1 = consistent): %.3f over %ld updates; "
                  "%.1f %% above the chi2 99 %% quantile, %.1f %% below its 1 %% quantile (1 %% each when consistent)\n",
                  gate_nees.perDof(), gate_nees.samples, 100.0 * gate_nees.fractionAbove(),
                  100.0 * gate_nees.fractionBelow());
    std::printf("beacon pixel noise used at the end of a race: median %.3g px (min %.3g, max %.3g)\n",
                percentile(pixel_stds, 0.5), percentile(pixel_stds, 0), percentile(pixel_stds, 1));
    std::printf("wall time %.1f s: %.1f races per minute on %d jobs\n", wall, races.size() / wall * 60.0, jobs);
    return completed == static_cast<int>(races.size()) ? 0 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "batch_racer: %s\n", e.what());
    return 1;
  }
}
