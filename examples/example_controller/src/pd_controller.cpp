// An example controller plugin for drone_racing (include/drone_racing/plugins.h), in its own catkin package:
//   roslaunch drone_racing race.launch controller_plugin:=drone_racing_example_controller/PdController
// PD on position with the reference's acceleration and the vehicle's drag as feed-forward gives the desired
// force; its direction and the reference yaw give the desired attitude; the body rates are the flatness
// feed-forward from the reference jerk plus a proportional attitude error (the vee of R_des^T R). The node
// around it clamps every command to the vehicle's limits and runs the watchdog and fail-safe.
// Gains: private parameters of the controller node, ~pd/kp, ~pd/kd, ~pd/k_att, ~pd/rate_boost.
#include <drone_racing/plugins.h>
#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace example_controller {

class PdController : public drone_racing::ControllerPlugin {
 public:
  void initialize(ros::NodeHandle& pnh, const dr::ControlLimits& limits) override {
    limits_ = limits;
    kp_ = pnh.param("pd/kp", 20.0);
    kd_ = pnh.param("pd/kd", 8.0);
    k_att_ = pnh.param("pd/k_att", 15.0);
    k_yaw_ = pnh.param("pd/k_yaw", 2.0);
    boost_ = pnh.param("pd/rate_boost", 4.0);  // the simulator's rate loop lags: ask (boost - 1) x the error more
    for (double g : {kp_, kd_, k_att_, k_yaw_, boost_})
      if (!(g >= 0.0 && g <= 1000.0))
        throw std::runtime_error(pnh.resolveName("pd") + ": every gain must be in [0, 1000]");
  }

  dr::RateThrustCommand compute(const dr::VehicleState& s, const dr::FlatReference& r) override {
    const Eigen::Vector3d z_w(0, 0, 1);
    const double m = limits_.mass, g = limits_.gravity, c = limits_.drag_coefficient;
    // Desired force: PD + reference acceleration + gravity + the drag the vehicle will feel at the reference speed.
    Eigen::Vector3d f = m * (kp_ * (r.p - s.p) + kd_ * (r.v - s.v) + r.a + g * z_w + c * r.v.norm() * r.v);
    // Tilt limit: keep the vertical part, shorten the horizontal one.
    const double h_max = std::max(f.z(), 0.1 * m * g) * std::tan(limits_.max_tilt);
    Eigen::Vector2d h = f.head<2>();
    if (h.norm() > h_max) f.head<2>() = h * (h_max / h.norm());
    f.z() = std::max(f.z(), 0.1 * m * g);

    const Eigen::Matrix3d R = s.q.toRotationMatrix();
    const Eigen::Vector3d zb_des = f.normalized();
    const Eigen::Vector3d xc(std::cos(r.yaw), std::sin(r.yaw), 0.0);
    Eigen::Vector3d yb_des = zb_des.cross(xc);
    if (yb_des.norm() < 1e-6) yb_des = R.col(1);
    yb_des.normalize();
    Eigen::Matrix3d R_des;
    R_des << yb_des.cross(zb_des), yb_des, zb_des;

    dr::RateThrustCommand cmd;
    cmd.t = s.t;
    cmd.thrust = f.dot(R.col(2));  // the part of the force along the current thrust axis
    // Attitude error e_R = 1/2 vee(R_des^T R - R^T R_des), and the flatness feed-forward of the jerk.
    const Eigen::Matrix3d E = 0.5 * (R_des.transpose() * R - R.transpose() * R_des);
    const Eigen::Vector3d e_r(E(2, 1), E(0, 2), E(1, 0));
    const double thrust_acc = std::max(f.norm() / m, 0.1 * g);
    const Eigen::Vector3d h_w = (r.j - zb_des.dot(r.j) * zb_des) / thrust_acc;
    const Eigen::Vector3d ff(-h_w.dot(R_des.col(1)), h_w.dot(R_des.col(0)), r.yaw_rate * zb_des.z());
    Eigen::Vector3d w_c = ff - Eigen::Vector3d(k_att_, k_att_, k_yaw_).cwiseProduct(e_r);
    cmd.rates = w_c + (boost_ - 1.0) * (w_c - s.w);
    return cmd;
  }

 private:
  dr::ControlLimits limits_;
  double kp_ = 20, kd_ = 8, k_att_ = 15, k_yaw_ = 2, boost_ = 4;
};

}  // namespace example_controller

PLUGINLIB_EXPORT_CLASS(example_controller::PdController, drone_racing::ControllerPlugin)
