// The built-in controllers and planners as pluginlib plugins (plugins.xml): the library pluginlib loads
// for controller_plugin:=drone_racing/GeometricController and the others; it links, and is linked by, nothing
// else, so a node that loads it gets the same code the built-in path runs (common/builtin_plugins.h).
#include <pluginlib/class_list_macros.hpp>

#include "common/builtin_plugins.h"

PLUGINLIB_EXPORT_CLASS(dr::GeometricControllerPlugin, drone_racing::ControllerPlugin)
PLUGINLIB_EXPORT_CLASS(dr::SmallAngleControllerPlugin, drone_racing::ControllerPlugin)
PLUGINLIB_EXPORT_CLASS(dr::MinSnapShortHorizonPlugin, drone_racing::ShortHorizonPlugin)
PLUGINLIB_EXPORT_CLASS(dr::MinAccelerationLongHorizonPlugin, drone_racing::LongHorizonPlugin)
