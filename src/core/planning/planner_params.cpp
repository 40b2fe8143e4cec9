#include "planning/planner_params.h"

#include <algorithm>
#include <cmath>

#include "common/types.h"

namespace dr {

double DynamicLimits::unseenSpeed() const {
  if (v_unseen <= 0.0) return 0.0;
  if (camera_vfov_deg <= 0.0 || drag_coefficient <= 0.0) return v_unseen;
  const double tilt = (0.5 * camera_vfov_deg - unseen_view_margin_deg) * M_PI / 180.0;
  return std::min(v_unseen, std::sqrt(kGravity * std::tan(tilt) / drag_coefficient));
}

double DynamicLimits::unseenSpeed(double distance) const {
  const double far = unseenSpeed();
  if (!(v_unseen_near > 0.0) || !(v_unseen_near < far)) return far;
  const double s = std::clamp((distance - unseen_near_distance) / unseen_ramp_distance, 0.0, 1.0);
  return std::min(far, 0.5 * std::ceil((v_unseen_near + (far - v_unseen_near) * s) / 0.5));
}

DynamicLimits DynamicLimits::fromYaml(const YamlFile& y) {
  DynamicLimits l;
  l.v_max = y.getDouble("v_max", 0.1, 50.0);
  l.a_max = y.getDouble("a_max", 0.1, 100.0);
  l.thrust_accel_min = y.getDouble("thrust_accel_min", 0.0, 9.0);
  l.thrust_accel_max = y.getDouble("thrust_accel_max", 10.0, 100.0);
  l.roll_pitch_rate_max = y.getDouble("roll_pitch_rate_max", 0.1, 50.0);
  l.tilt_max_deg = y.getDouble("tilt_max_deg", l.tilt_max_deg, 10.0, 180.0);
  l.tilt_gate_deg = y.getDouble("tilt_gate_deg", l.tilt_gate_deg, 0.0, 180.0);
  l.tilt_gate_distance = y.getDouble("tilt_gate_distance", l.tilt_gate_distance, 0.0, 100.0);
  if (l.tilt_gate_deg > l.tilt_max_deg)
    y.fail("tilt_gate_deg", std::to_string(l.tilt_gate_deg) + " deg is above tilt_max_deg " +
                                std::to_string(l.tilt_max_deg) + ": the limit near a waypoint is the tighter one");
  l.drag_coefficient = y.getDouble("drag_coefficient", l.drag_coefficient, 0.0, 10.0);
  l.v_unseen = y.getDouble("v_unseen", l.v_unseen, 0.0, 50.0);
  l.unseen_std = y.getDouble("unseen_std", l.unseen_std, 0.0, 100.0);
  l.v_unseen_near = y.getDouble("v_unseen_near", l.v_unseen_near, 0.0, 50.0);
  l.unseen_near_distance = y.getDouble("unseen_near_distance", l.unseen_near_distance, 0.0, 100.0);
  l.unseen_ramp_distance = y.getDouble("unseen_ramp_distance", l.unseen_ramp_distance, 0.1, 100.0);
  l.camera_vfov_deg = y.getDouble("camera_vfov_deg", l.camera_vfov_deg, 0.0, 179.0);
  l.unseen_view_margin_deg = y.getDouble("unseen_view_margin_deg", l.unseen_view_margin_deg, 0.0, 89.0);
  if (l.camera_vfov_deg > 0.0 && !(l.unseen_view_margin_deg < 0.5 * l.camera_vfov_deg))
    y.fail("unseen_view_margin_deg", std::to_string(l.unseen_view_margin_deg) +
                                         " deg must be less than half of camera_vfov_deg " +
                                         std::to_string(l.camera_vfov_deg));
  return l;
}

TimeAllocationParams TimeAllocationParams::fromYaml(const YamlFile& y) {
  TimeAllocationParams p;
  p.method = y.getEnum("method", {"thesis", "min_time"}) == "thesis" ? Method::Thesis : Method::MinTime;
  p.nominal_speed = y.getDouble("nominal_speed", 0.1, 50.0);
  p.all_limits = y.getBool("all_limits", p.all_limits);
  p.alpha_growth = y.getDouble("alpha_growth", 1.001, 3.0);
  p.max_iterations = y.getInt("max_iterations", 1, 1000);
  p.tighten_passes = y.getInt("tighten_passes", p.tighten_passes, 0, 20);
  p.tighten_step = y.getDouble("tighten_step", p.tighten_step, 0.5, 0.99);
  p.min_piece_duration = y.getDouble("min_piece_duration", 1e-3, 10.0);
  p.samples_per_piece = y.getInt("samples_per_piece", 2, 1000);
  MinTimeParams& m = p.min_time;
  m.effort_weight = y.getDouble("min_time_effort_weight", m.effort_weight, 0.0, 1.0);
  m.penalty_weight = y.getDouble("min_time_penalty_weight", m.penalty_weight, 1.0, 1e9);
  m.margin = y.getDouble("min_time_margin", m.margin, 0.5, 1.0);
  m.max_iterations = y.getInt("min_time_iterations", m.max_iterations, 1, 10000);
  p.min_time_floor = y.getDouble("min_time_floor", p.min_time_floor, -100.0, 100.0);
  p.min_time_hold_uncertain = y.getBool("min_time_hold_uncertain", p.min_time_hold_uncertain);
  p.min_time_warm_start = y.getBool("min_time_warm_start", p.min_time_warm_start);
  return p;
}

GateParams GateParams::fromYaml(const YamlFile& y) {
  GateParams p;
  p.approach_distance = y.getDouble("approach_distance", 0.0, 10.0);
  p.collision_radius = y.getDouble("collision_radius", 0.0, 1.0);
  p.sequencer_margin = y.getDouble("sequencer_margin", 0.0, 5.0);
  p.min_waypoint_distance = y.getDouble("min_waypoint_distance", 0.0, 10.0);
  p.end_speed = y.getDouble("end_speed", 0.0, 50.0);
  p.free_end = y.getBool("free_end", p.free_end);
  p.exit_distance = y.getDouble("exit_distance", p.exit_distance, 0.0, 10.0);
  p.exit_turn_deg = y.getDouble("exit_turn_deg", p.exit_turn_deg, 0.0, 180.0);
  p.entry_turn_deg = y.getDouble("entry_turn_deg", p.entry_turn_deg, 0.0, 180.0);
  p.entry_distance = y.getDouble("entry_distance", p.entry_distance, 0.0, 10.0);
  p.free_crossings = y.getBool("free_crossings", p.free_crossings);
  p.crossing_margin = y.getDouble("crossing_margin", p.crossing_margin, 0.0, 10.0);
  p.crossing_min_height = y.getDouble("crossing_min_height", p.crossing_min_height, 0.0, 100.0);
  p.crossing_std_factor = y.getDouble("crossing_std_factor", p.crossing_std_factor, 0.0, 10.0);
  p.crossing_depth = y.getDouble("crossing_depth", p.crossing_depth, 0.0, 1.0);
  p.crossing_oblique_deg = y.getDouble("crossing_oblique_deg", p.crossing_oblique_deg, 0.0, 89.0);
  p.crossing_correction_accel = y.getDouble("crossing_correction_accel", p.crossing_correction_accel, 0.0, 100.0);
  return p;
}

YawParams YawParams::fromYaml(const YamlFile& y) {
  YawParams p;
  p.yaw_rate_max = y.getDouble("yaw_rate_max", 0.01, 50.0);
  p.min_speed = y.getDouble("min_speed", 0.0, 10.0);
  p.sample_dt = y.getDouble("sample_dt", 1e-4, 1.0);
  p.look_ahead = y.getDouble("look_ahead", p.look_ahead, 0.0, 5.0);
  const std::string g = y.getEnum("gaze", "none", {"none", "uncertain", "all"});
  p.gaze = g == "none" ? Gaze::None : g == "uncertain" ? Gaze::Uncertain : Gaze::All;
  p.gaze_min_distance = y.getDouble("gaze_min_distance", p.gaze_min_distance, 0.0, 100.0);
  return p;
}

LongHorizonParams LongHorizonParams::fromYaml(const YamlFile& y) {
  LongHorizonParams p;
  p.rate = y.getDouble("rate", 60.0, 1000.0);  // the brief: at least 60 Hz
  p.max_deviation = y.getDouble("max_deviation", 0.0, 100.0);
  p.keep_timing = y.getBool("keep_timing", p.keep_timing);
  if (y.has("settle_time")) {  // optional: 0, off
    p.settle_time = y.getDouble("settle_time", 0.0, 1.0);
    p.settle_body_rate = y.getDouble("settle_body_rate", 0.0, 100.0);
  }
  p.stop_accel = y.getDouble("stop_accel", p.stop_accel, 0.0, 100.0);
  p.stop_clearance = y.getDouble("stop_clearance", p.stop_clearance, 0.0, 10.0);
  p.drag_prior_std = y.getDouble("drag_prior_std", p.drag_prior_std, 0.0, 10.0);
  p.drag_force_std = y.getDouble("drag_force_std", p.drag_force_std, 1e-3, 100.0);
  p.drag_step = y.getDouble("drag_step", p.drag_step, 1e-4, 1.0);
  p.drag_hold = y.getDouble("drag_hold", p.drag_hold, 0.0, 10.0);
  return p;
}

ShortHorizonParams ShortHorizonParams::fromYaml(const YamlFile& y) {
  ShortHorizonParams p;
  p.horizon = y.getDouble("horizon", 0.05, 10.0);
  p.max_deviation = y.getDouble("max_deviation", 0.0, 100.0);
  p.sample_interval = y.getDouble("sample_interval", 0.01, 10.0);
  if (p.sample_interval > p.horizon)
    y.fail("sample_interval", "t_d = " + std::to_string(p.sample_interval) + " must not exceed horizon t_h = " +
                                  std::to_string(p.horizon));
  p.merge_time = y.getDouble("merge_time", p.merge_time, 0.0, 10.0);  // optional: 0, the thesis
  if (p.merge_time > p.horizon)  // the offset would still be there at the horizon's end state
    y.fail("merge_time",
           std::to_string(p.merge_time) + " s must not exceed horizon t_h = " + std::to_string(p.horizon));
  p.search_window = y.getDouble("search_window", 0.01, 10.0);
  p.search_step = y.getDouble("search_step", 1e-4, 1.0);
  p.decimation = y.getInt("decimation", 1, 1000);
  p.path_rate = y.getDouble("path_rate", 0.1, 1000.0);
  return p;
}

PlannerParams PlannerParams::load(const std::string& path) {
  const YamlFile y = YamlFile::load(path);
  const PlannerParams p = fromYaml(y);
  y.refuseUnknownKeys();
  return p;
}

PlannerParams PlannerParams::fromYaml(const YamlFile& y) {
  PlannerParams p;
  p.limits = DynamicLimits::fromYaml(y.child("limits"));
  p.allocation = TimeAllocationParams::fromYaml(y.child("time_allocation"));
  p.gates = GateParams::fromYaml(y.child("gates"));
  p.yaw = YawParams::fromYaml(y.child("yaw"));
  p.long_horizon = LongHorizonParams::fromYaml(y.child("long_horizon"));
  p.short_horizon = ShortHorizonParams::fromYaml(y.child("short_horizon"));
  return p;
}

}  // namespace dr
