// Controllers of thesis chapter 4: state + flat reference in, body rates + collective thrust out (RateThrust).
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "control/limits.h"

namespace dr {

class Controller {
 public:
  virtual ~Controller();
  // Never returns a non-finite command; thrust and rates are within the limits.
  // An invalid state or reference (NaN, non-unit quaternion) gives hoverCommand.
  virtual RateThrustCommand compute(const VehicleState& state, const FlatReference& ref) = 0;
  virtual std::string name() const = 0;
  virtual const ControlLimits& limits() const = 0;
};

// Options that a tool or node may force over the values in config/controller.yaml.
struct ControllerOverrides {
  std::optional<bool> feedforward;       // flatness body-rate feed-forward
  std::optional<bool> drag_feedforward;  // + c |v| v drag compensation
};

// The gains `key` of a controller section: 3 numbers, each in [0, 1000] (else ConfigError).
Eigen::Vector3d readGains(const YamlFile& section, const std::string& key);

// kind: "small_angle" | "geometric"; controller_yaml: config/controller.yaml (sections small_angle / geometric).
// Throws ConfigError on an unknown kind or a bad gain.
std::unique_ptr<Controller> makeController(const std::string& kind, const YamlFile& controller_yaml,
                                           const ControlLimits& limits, const ControllerOverrides& overrides = {});

}  // namespace dr
