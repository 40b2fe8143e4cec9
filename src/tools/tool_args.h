// What batch_racer and point_mass_bound read from their command lines alike: a flag's number, a folder's
// *.yaml files, the draws of a course's true gates (--seeds, --gates-dir), and a percentile of their figures.
#pragma once
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "sim/course.h"

namespace dr::tools {

// "<tool>: why" and the tool's usage on stderr, exit 2 (each tool defines it).
[[noreturn]] void usage(const std::string& why);

// A flag's number: the whole text must be a finite number within [lo, hi] (the range the YAML path checks).
inline double number(const std::string& flag, const std::string& text, double lo, double hi) {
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

// The *.yaml files of the folder given to `flag`, sorted.
inline std::vector<std::filesystem::path> yamlFiles(const std::string& flag, const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) usage(flag + " " + dir + " is not a folder");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// The true gates a race is flown with: the nominal ones, a seed's draw, or a file of true corners or of perturbations.
struct Draw {
  std::string label;  // "nominal", "seed 3" or the file's name
  std::string kind;   // nominal | seed | locations | perturbation
  uint64_t seed = 0;
  std::string file;
};

// --seeds A:B (inclusive) or a,b,c.
inline std::vector<Draw> parseSeeds(const std::string& s) {
  std::vector<Draw> out;
  auto add = [&](long v) {
    if (v < 0) usage("seeds must be >= 0");
    out.push_back({"seed " + std::to_string(v), "seed", static_cast<uint64_t>(v), ""});
  };
  try {
    const size_t colon = s.find(':');
    if (colon != std::string::npos) {
      const long a = std::stol(s.substr(0, colon)), b = std::stol(s.substr(colon + 1));
      if (b < a) usage("seed range " + s + " is empty");
      for (long v = a; v <= b; ++v) add(v);
    } else {
      for (size_t p = 0, q; p <= s.size(); p = q + 1) {
        q = std::min(s.find(',', p), s.size());
        add(std::stol(s.substr(p, q - p)));
      }
    }
  } catch (const std::logic_error&) {
    usage("--seeds '" + s + "' is not A:B or a,b,c");
  }
  return out;
}

// --gates-dir: the folder's gate_locations_*.yaml, else its perturbed_gates_*.yaml, in file order (a folder of
// official draws has both kinds for each K: the true corners, gate_locations, are flown).
inline std::vector<Draw> parseGatesDir(const std::string& dir) {
  const std::vector<std::filesystem::path> files = yamlFiles("--gates-dir", dir);
  auto named = [](const std::filesystem::path& p, const char* prefix) {
    return p.filename().string().rfind(prefix, 0) == 0;
  };
  const bool locations = std::any_of(files.begin(), files.end(), [&](auto& p) { return named(p, "gate_locations"); });
  std::vector<Draw> out;
  for (const auto& p : files)
    if (named(p, locations ? "gate_locations" : "perturbed_gates"))
      out.push_back({p.filename().string(), locations ? "locations" : "perturbation", 0, p.string()});
  if (out.empty()) usage("no gate_locations_*.yaml or perturbed_gates_*.yaml in " + dir);
  return out;
}

// Sets the course's true gates to the draw's; seeded draws within bound_scale x each gate's bound, perturbation
// files checked against the same.
inline void applyDraw(const Draw& d, double bound_scale, Course* course) {
  if (d.kind == "seed") course->setTrueFromSeed(d.seed, bound_scale);
  else if (d.kind == "locations") course->setTrueFromLocations(d.file);
  else if (d.kind == "perturbation") course->setTrueFromPerturbation(d.file, bound_scale);
  else course->setTrueNominal();
}

// The q-quantile of v, linear between the nearest ranks (NaN for none).
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double idx = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(idx), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - lo) * (v[hi] - v[lo]);
}

}  // namespace dr::tools
