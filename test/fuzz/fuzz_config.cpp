// Every YAML loader on arbitrary text: it loads or throws ConfigError (never crashes, never another
// exception type). The first byte picks the loader; the rest is the file's text.
#include <fstream>
#include <unistd.h>

#include "common/gate_corners.h"
#include "control/geometric.h"
#include "control/limits.h"
#include "control/small_angle.h"
#include "estimation/state_estimator.h"
#include "fuzz_common.h"
#include "perception/gate_perception.h"
#include "planning/planner_params.h"
#include "sim/course.h"
#include "sim/simulator.h"

using namespace dr;

namespace {
std::string tempFile(const std::string& tag, const std::string& text) {
  const std::string path = "/tmp/dr_fuzz_" + std::to_string(getpid()) + "_" + tag + ".yaml";
  std::ofstream(path) << text;
  return path;
}
const std::string kRoot = DR_SOURCE_DIR;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dr_fuzz::Bytes in(data, size);
  const int which = in.byte() % 11;
  const std::string text = in.rest();
  try {
    const YamlFile y = YamlFile::fromString(text, "fuzz.yaml");
    switch (which) {
      case 0: PlannerParams::fromYaml(y); break;
      case 1: GatePerceptionParams::fromYaml(y); break;
      case 2: StateEstimatorParams::fromYaml(y, YamlFile::load(kRoot + "/config/vehicle/flightgoggles.yaml")); break;
      case 3: StateEstimatorParams::fromYaml(YamlFile::load(kRoot + "/config/estimator.yaml"), y); break;
      case 4: SimParams::fromYaml(y); break;
      case 5: ControlLimits::fromYaml(y, YamlFile::load(kRoot + "/config/controller.yaml")); break;
      case 6:
        GeometricParams::fromYaml(y.child("geometric"));
        SmallAngleParams::fromYaml(y.child("small_angle"));
        break;
      case 7: loadNominalGates(y); break;
      case 8: {  // a challenge file against a two-gate nominal map
        const std::string nom = tempFile("nom", "GateA:\n  nominal_location: [[10, -1, 1], [10, 1, 1], [10, 1, 3], [10, -1, 3]]\n"
                                                "  perturbation_bound: [1, 1, 10]\n");
        Course::load(tempFile("ch", text), nom);
        break;
      }
      case 9: {  // a nominal map, then a gate-locations and a perturbation file of the same text
        const std::string ch = tempFile("ch9", "flightgoggles_uav_dynamics:\n  init_pose: [0, 0, 1, 0, 0, 0, 1]\n"
                                               "timeout: 10\ngate_width: 0.3\ngate_names: [GateA]\n");
        const std::string f = tempFile("nom9", text);
        Course c = Course::load(ch, f);
        for (const Gate& g : c.nominalGates()) DR_FUZZ_REQUIRE(checkGateCorners(g.corners).empty());
        try {
          c.setTrueFromLocations(f);
        } catch (const ConfigError&) {
        }
        c.setTrueFromPerturbation(f);
        for (const Gate& g : c.trueGates()) DR_FUZZ_REQUIRE(g.center().allFinite());
        break;
      }
      default: readGateCorners(y, "nominal_location"); break;
    }
  } catch (const ConfigError&) {
    // the expected refusal
  }
  return 0;
}
