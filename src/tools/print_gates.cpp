// Prints the true gates of a course in FlightGoggles' gate-locations format
// (<gate>: location: [[x, y, z] x4]), loadable again with --locations.
//   print_gates [--course F | --challenge F --nominal F] [--data DIR] [--locations F | --perturbation F | --seed N]
//               [--pivots flightgoggles|corner_mean]
// Default course: config/courses/alphapilot_final.yaml (the AlphaPilot final course).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>

#include "sim/course.h"

namespace {
int usage(const char* msg) {
  std::fprintf(stderr, "print_gates: %s\nusage: print_gates [--course F | --challenge F --nominal F] [--data DIR] "
                       "[--locations F | --perturbation F | --seed N] [--pivots flightgoggles|corner_mean]\n", msg);
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  std::string data, course, challenge, nominal, locations, perturbation, seed, pivots = "flightgoggles";
  const std::map<std::string, std::string*> flags{{"--data", &data}, {"--course", &course},
      {"--challenge", &challenge}, {"--nominal", &nominal}, {"--locations", &locations},
      {"--perturbation", &perturbation}, {"--seed", &seed}, {"--pivots", &pivots}};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(("missing value after " + a).c_str());
    if (!flags.count(a)) return usage(("unknown option " + a).c_str());
    *flags.at(a) = argv[++i];
  }
  if (!locations.empty() + !perturbation.empty() + !seed.empty() > 1)
    return usage("give at most one of --locations, --perturbation, --seed");
  if (pivots != "flightgoggles" && pivots != "corner_mean") return usage(("bad --pivots " + pivots).c_str());
  if (!course.empty() && (!challenge.empty() || !nominal.empty()))
    return usage("give --course or --challenge/--nominal, not both");
  if (!course.empty() && pivots != "flightgoggles") return usage("--pivots applies to --challenge/--nominal");
  try {
    const bool pair = !challenge.empty() || !nominal.empty() || pivots != "flightgoggles";
    if (pair && challenge.empty()) challenge = dr::alphapilotFile("challenge_final.yaml", data);
    if (pair && nominal.empty()) nominal = dr::alphapilotFile("nominal_gate_locations.yaml", data);
    dr::Course c = pair ? dr::Course::load(challenge, nominal,
                                           pivots == "corner_mean" ? dr::Course::PivotModel::CornerMean
                                                                   : dr::Course::PivotModel::FlightGoggles)
                        : dr::Course::loadFile(course.empty() ? dr::Course::defaultFile() : course, data);
    if (!locations.empty()) c.setTrueFromLocations(locations);
    if (!perturbation.empty()) c.setTrueFromPerturbation(perturbation);
    if (!seed.empty()) {
      char* end = nullptr;
      errno = 0;
      const unsigned long long s = std::strtoull(seed.c_str(), &end, 10);
      if (*end || errno || seed[0] == '-')
        return usage(("--seed '" + seed + "' is not a non-negative integer").c_str());
      c.setTrueFromSeed(s);
    }
    std::cout << "# true gates of '" << c.challengeName() << "' from " << c.trueSource() << "\n"
              << c.trueLocationsYaml();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "print_gates: %s\n", e.what());
    return 1;
  }
  return 0;
}
