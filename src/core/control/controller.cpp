#include "control/controller.h"

#include "control/geometric.h"
#include "control/small_angle.h"

namespace dr {

Controller::~Controller() = default;

Eigen::Vector3d readGains(const YamlFile& y, const std::string& key) {
  const Eigen::Vector3d v = y.getVector3(key);
  if (!(v.array() >= 0.0).all() || !(v.array() <= 1000.0).all()) y.fail(key, "each gain must be in [0, 1000]");
  return v;
}

std::unique_ptr<Controller> makeController(const std::string& kind, const YamlFile& yaml, const ControlLimits& limits,
                                           const ControllerOverrides& o) {
  auto overridden = [&](auto p) {
    if (o.feedforward) p.feedforward = *o.feedforward;
    if (o.drag_feedforward) p.drag_feedforward = *o.drag_feedforward;
    return p;
  };
  if (kind == "small_angle")
    return std::make_unique<SmallAngleController>(overridden(SmallAngleParams::fromYaml(yaml.child(kind))), limits);
  if (kind == "geometric")
    return std::make_unique<GeometricController>(overridden(GeometricParams::fromYaml(yaml.child(kind))), limits);
  throw ConfigError("controller kind '" + kind + "' unknown (small_angle | geometric)");
}

}  // namespace dr
