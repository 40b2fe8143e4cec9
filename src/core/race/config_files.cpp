#include "race/config_files.h"

#include "control/small_angle.h"
#include "control/geometric.h"
#include "estimation/state_estimator.h"
#include "perception/gate_perception.h"
#include "planning/planner_params.h"
#include "race/controller_stage.h"
#include "sim/pose_sensor.h"
#include "sim/simulator.h"

namespace dr {

YamlFile loadConfig(const std::string& path, ConfigKind kind, const std::string& vehicle) {
  const YamlFile y = YamlFile::load(path);
  if (kind == ConfigKind::Vehicle) {
    SimParams::fromYaml(y);  // with the camera's intrinsics (CameraParams::fromYaml)
  } else if (kind == ConfigKind::Profile) {
    PlannerParams::fromYaml(y);
  } else if (kind == ConfigKind::Controller) {
    ControlLimits::fromYaml(YamlFile::load(vehicle), y);
    ControllerStageParams::fromYaml(y);
    if (y.has("small_angle")) SmallAngleParams::fromYaml(y.child("small_angle"));
    if (y.has("geometric")) GeometricParams::fromYaml(y.child("geometric"));
  } else if (kind == ConfigKind::Perception) {
    GatePerceptionParams::fromYaml(y);
  } else {  // Estimator
    StateEstimatorParams::fromYaml(y, YamlFile::load(vehicle));
    if (y.has("pose_sensor")) PoseSensor::Params::fromYaml(y.child("pose_sensor"));
  }
  y.refuseUnknownKeys();
  return y;
}

}  // namespace dr
