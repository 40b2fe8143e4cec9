// A race's configuration files, read strictly: each is read whole, by every loader of its kind, and a key none of
// them knows is refused, naming the file, the key and the nearest known key (a misspelt key never passes
// silently). The nodes and the batch racer load every file through these.
#pragma once
#include <string>

#include "common/config.h"

namespace dr {

enum class ConfigKind {
  Vehicle,     // config/vehicle/: the airframe, its rate loop, sensors and camera
  Profile,     // config/profiles/: the planners
  Controller,  // config/controller.yaml: limits, fail-safe, the control laws
  Perception,  // config/perception.yaml
  Estimator,   // config/estimator.yaml: the state estimator and the simulator's pose sensor
};
// vehicle: the race's vehicle file (the controller's and the estimator's loaders read both); unused for Vehicle
// and Profile.
YamlFile loadConfig(const std::string& path, ConfigKind kind, const std::string& vehicle = "");

}  // namespace dr
