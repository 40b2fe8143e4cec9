// Headless batch racer: flies N races with the same core modules, config files and rates as the
// ROS node graph (race/race_runner), prints progress and a summary, writes one results YAML each.
//
//   batch_racer [--seeds 0:99 | --seeds 0,4,7 | --gates-dir DIR] [--controller geometric|small_angle]
//               [--estimator pose_differencing|ekf] [--profile config/planner.yaml] [--config-dir config]
//               [--perception config/perception.yaml]
//               [--pixel-noise PX] [--dropout P] [--mislabel P] [--out DIR] [--noise-seed N]
//               [--log race.csv]  (60 Hz log of the last race: state, reference, gate-estimate errors)
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

#include "race/race_runner.h"

namespace fs = std::filesystem;
using namespace dr;

namespace {

struct RaceSpec {
  std::string label;  // "seed 3" or a file name
  std::string kind;   // seed | locations | perturbation
  uint64_t seed = 0;
  std::string file;
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "batch_racer: " << why << "\n"
            << "usage: batch_racer [--seeds A:B | --seeds a,b,c | --gates-dir DIR] [--controller K] [--estimator M]\n"
            << "       [--profile FILE] [--perception FILE] [--config-dir DIR] [--pixel-noise PX] [--dropout P] [--mislabel P]\n"
            << "       [--out DIR] [--noise-seed N] [--decimation K] [--max-time S] [--verbose] [--log CSV]\n";
  std::exit(2);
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
  int decimation = 4;
  double max_time = 0;
  std::string log_csv;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--seeds") races = parseSeeds(next());
      else if (a == "--gates-dir") races = parseDir(next());
      else if (a == "--controller") controller = next();
      else if (a == "--estimator") estimator = next();
      else if (a == "--profile") profile = next();
      else if (a == "--perception") perception_file = next();
      else if (a == "--config-dir") config_dir = next();
      else if (a == "--pixel-noise") pixel_noise = std::stod(next());
      else if (a == "--dropout") dropout = std::stod(next());
      else if (a == "--mislabel") mislabel = std::stod(next());
      else if (a == "--out") out_dir = next();
      else if (a == "--noise-seed") noise_seed = std::stoull(next());
      else if (a == "--decimation") decimation = std::stoi(next());
      else if (a == "--max-time") max_time = std::stod(next());
      else if (a == "--verbose") verbose = true;
      else if (a == "--log") log_csv = next();
      else if (a == "--help" || a == "-h") usage("help");
      else usage("unknown argument " + a);
    } catch (const std::logic_error&) {
      usage("bad value for " + a);
    }
  }
  if (races.empty()) races = parseSeeds("0:9");
  if (controller != "geometric" && controller != "small_angle") usage("--controller " + controller);
  if (estimator != "pose_differencing" && estimator != "ekf") usage("--estimator " + estimator);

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
    Course base = Course::load(config_dir + "/alphapilot/challenge_final.yaml",
                               config_dir + "/alphapilot/nominal_gate_locations.yaml");
    if (!out_dir.empty()) fs::create_directories(out_dir);

    std::printf("batch_racer: %zu races, %s controller, %s estimator, profile %s, pixel noise %.2f px, dropout %.2f\n",
                races.size(), controller.c_str(), estimator.c_str(), cfg.planner_file.c_str(),
                sp.camera.pixel_noise_std, sp.camera.dropout_probability);
    std::vector<double> laps, scores, pass_errors;
    int completed = 0, all_gates = 0, collisions = 0, timeouts = 0, other = 0;
    auto wall0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < races.size(); ++i) {
      const RaceSpec& r = races[i];
      Course course = base;
      if (r.kind == "seed") course.setTrueFromSeed(r.seed);
      else if (r.kind == "locations") course.setTrueFromLocations(r.file);
      else course.setTrueFromPerturbation(r.file);
      auto t0 = std::chrono::steady_clock::now();
      RaceRunOptions opt;
      opt.noise_seed = noise_seed + r.seed;
      opt.max_sim_time = max_time;
      opt.verbose = verbose;
      opt.record = !log_csv.empty();
      RaceRunResult res = flyRace(sp, course, cfg, opt);
      double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const Referee& ref = res.referee;
      std::string outcome = Referee::outcomeName(ref.outcome());
      if (ref.outcome() == Referee::Outcome::Completed) {
        ++completed;
        if (ref.gatesPassed() == static_cast<int>(ref.gates().size())) ++all_gates;
        laps.push_back(ref.lapTime());
      } else if (ref.outcome() == Referee::Outcome::Collision) {
        ++collisions;
      } else if (ref.outcome() == Referee::Outcome::Timeout) {
        ++timeouts;
      } else {
        ++other;
      }
      scores.push_back(ref.score());
      for (const auto& e : res.gates)
        if (std::isfinite(e.error_at_pass)) pass_errors.push_back(e.error_at_pass);
      std::printf("[%3zu/%zu] %-22s %-10s %2d/%zu gates  lap %7.3f s  score %7.3f  vmax %5.2f m/s  gate err %.2f m  (%.2f s wall)%s%s\n",
                  i + 1, races.size(), r.label.c_str(), outcome.c_str(), ref.gatesPassed(), ref.gates().size(),
                  ref.outcome() == Referee::Outcome::Completed ? ref.lapTime() : 0.0, ref.score(), ref.maxSpeed(),
                  res.maxGateError, wall, ref.collisionWith().empty() ? "" : " hit ",
                  ref.collisionWith().c_str());
      if (verbose)
        for (const auto& e : res.gates)
          std::printf("    %-7s accepted %4u rejected %4u  error at the pass %.3f m, at the end %.3f m\n", e.name.c_str(),
                      e.accepted, e.rejected, e.error_at_pass, e.error);
      std::fflush(stdout);
      if (!log_csv.empty()) {  // 60 Hz log of the (last) race: state, reference, gate-estimate errors
        FILE* f = std::fopen(log_csv.c_str(), "w");
        if (!f) throw std::runtime_error(log_csv + ": cannot write");
        std::fprintf(f, "t,x,y,z,speed,ref_x,ref_y,ref_z");
        for (const auto& g : course.raceGateNames()) std::fprintf(f, ",err_%s", g.c_str());
        std::fprintf(f, "\n");
        for (const auto& l : res.log) {
          std::fprintf(f, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", l.t, l.p.x(), l.p.y(), l.p.z(), l.v.norm(),
                       l.ref_p.x(), l.ref_p.y(), l.ref_p.z());
          for (double e : l.gate_error) std::fprintf(f, ",%.4f", e);
          std::fprintf(f, "\n");
        }
        std::fclose(f);
      }
      if (!out_dir.empty()) {
        std::string name = r.kind == "seed" ? "seed_" + std::to_string(r.seed) : fs::path(r.file).stem().string();
        std::string path = out_dir + "/" + name + ".yaml";
        FILE* f = std::fopen(path.c_str(), "w");
        if (!f) throw std::runtime_error(path + ": cannot write");
        std::fprintf(f, "race: '%s'\ncontroller: %s\nestimator: %s\n%s", r.label.c_str(), controller.c_str(),
                     estimator.c_str(), ref.resultsYaml().c_str());
        std::fclose(f);
      }
    }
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
    if (!pass_errors.empty())
      std::printf("gate estimate error when the gate is passed: median %.3f m, p95 %.3f m, max %.3f m (%zu passes)\n",
                  percentile(pass_errors, 0.5), percentile(pass_errors, 0.95), percentile(pass_errors, 1.0),
                  pass_errors.size());
    std::printf("wall time %.1f s: %.1f races per minute\n", wall, races.size() / wall * 60.0);
    return completed == static_cast<int>(races.size()) ? 0 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "batch_racer: %s\n", e.what());
    return 1;
  }
}
