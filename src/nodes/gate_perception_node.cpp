// gate_perception_node: IR beacons + estimated pose in, gate estimates out (thesis sec. 6.2).
// A thin shell around the perception stage (race/perception_stage.h, dr::GatePerception).
//
// Subscribes  /uav/camera/left/ir_beacons   (drone_racing/IRMarkerArray)
//             /uav/camera/left/camera_info  (sensor_msgs/CameraInfo; until one arrives the
//                                            ~vehicle file's camera section is used)
//             /drone_racing/odometry        (nav_msgs/Odometry, the estimator's; the one nearest
//                                            to the beacon stamp, the render time, is used; its pose
//                                            covariance adds to the beacons' pixel noise)
// Publishes   /drone_racing/gate_estimates          (drone_racing/GateEstimateArray, race order,
//                                                    one per beacon message)
//             /drone_racing/gate_estimates/markers  (visualization_msgs/MarkerArray)
// ~source vio: subscribes only /drone_racing/vio/gates (the state estimator's gates, estimated jointly
//             with the drone, estimator mode vio) and relays the race gates on the same outputs.
// Parameters  /uav/gate_names, /uav/GateN/nominal_location (set by the simulator bridge; waited for)
//             ~source   beacons (default: PnP + filter, as config) | vio
//             ~config   path of config/perception.yaml
//             ~vehicle  path of config/vehicle/flightgoggles.yaml (camera fallback)
// tf_static   uav/imu -> uav/camera/left; until it is found the FlightGoggles value is used.
#include <drone_racing/GateEstimateArray.h>
#include <sensor_msgs/CameraInfo.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <visualization_msgs/MarkerArray.h>

#include <map>
#include <memory>

#include "common/lockstep.h"
#include "common/node_main.h"
#include "common/ros_common.h"
#include "race/perception_stage.h"

namespace dr {

class GatePerceptionNode {
 public:
  GatePerceptionNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name) {
    const YamlFile config = loadConfigParam(pnh, "config", ConfigKind::Perception);
    const YamlFile vehicle = loadConfigParam(pnh, "vehicle", ConfigKind::Vehicle);
    const auto params = GatePerceptionParams::fromYaml(config);
    const CameraIntrinsics camera = CameraIntrinsics::fromYaml(vehicle.child("camera"));

    const RaceGateParams gates = loadRaceGateParams(nh);
    const std::vector<std::string>& race = gates.names;
    std::map<std::string, GateCorners> nominal;
    for (size_t i = 0; i < race.size(); ++i) nominal[race[i]] = gates.corners[i];
    stage_ = std::make_unique<PerceptionStage>(GatePerception(params, camera, defaultBodyToCamera(), nominal, race));
    perception_ = &stage_->perception();

    // Lockstep: a tick's odometry is handed over before its beacons (the pose they are seen from).
    lockstep_ = std::make_unique<Lockstep>(nh, pnh.param("lockstep", false),
                                           std::vector<std::string>{"state_estimator", "sim_bridge"}, 1.0, name);
    est_out_ = lockstep_->advertise<drone_racing::GateEstimateArray>("/drone_racing/gate_estimates", 10);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/drone_racing/gate_estimates/markers", 1);
    const std::string source = pnh.param<std::string>("source", "beacons");
    if (source == "vio") {
      lockstep_->subscribe("/drone_racing/vio/gates", "state_estimator", &GatePerceptionNode::onVio, this, 10);
      ROS_INFO("gate_perception_node: %zu race gates, relaying the VIO estimator's joint gates", race.size());
      return;
    }
    if (source != "beacons") throw ConfigError("~source: value '" + source + "' is not one of beacons | vio");
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    // Only the static transforms (the camera's): the 960 Hz /tf is not needed here.
    tf_static_sub_ = nh.subscribe<tf2_msgs::TFMessage>("/tf_static", 10, [this](const tf2_msgs::TFMessage::ConstPtr& m) {
      for (const auto& t : m->transforms) tf_buffer_->setTransform(t, "tf_static", true);
    });
    lockstep_->subscribe("/drone_racing/odometry", "state_estimator", &GatePerceptionNode::onOdometry, this, 200);
    lockstep_->subscribe("/uav/camera/left/ir_beacons", "sim_bridge", &GatePerceptionNode::onBeacons, this, 10);
    info_sub_ = nh.subscribe("/uav/camera/left/camera_info", 1, &GatePerceptionNode::onCameraInfo, this);
    ROS_INFO("gate_perception_node: %zu race gates, trust ball %.1f m, alpha %.2f", race.size(),
             params.trust_ball_radius, params.moving_average_alpha);
  }

 private:
  void onVio(const drone_racing::GateEstimateArray& m) {
    for (const auto& g : m.gates) {
      if (!perception_->estimate(g.name)) continue;  // not a race gate
      GateCorners c;
      bool ok = g.corners.size() == 4;
      for (size_t k = 0; ok && k < 4; ++k) c[k] = toEigen(g.corners[k]);
      if (!ok || !perception_->setJoint(g.name, c, g.uncertainty, g.accepted, g.rejected, m.header.stamp.toSec()))
        vio_drops_.drop("VIO gate " + g.name + " without 4 finite corners and a finite uncertainty");
    }
    publish(m.header.stamp);
  }

  void onCameraInfo(const sensor_msgs::CameraInfo& m) {
    if (have_info_) return;
    // width, height, fx, fy, cx, cy (K = [fx 0 cx; 0 fy cy; 0 0 1])
    const CameraIntrinsics c{static_cast<int>(m.width), static_cast<int>(m.height), m.K[0], m.K[4], m.K[2], m.K[5]};
    const CameraIntrinsics& cur = perception_->camera();
    auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
    if (c.width == cur.width && c.height == cur.height && near(c.fx, cur.fx) && near(c.fy, cur.fy) &&
        near(c.cx, cur.cx) && near(c.cy, cur.cy)) {  // confirms the file's: keep its very numbers (batch racer's)
      have_info_ = true;
      return;
    }
    if (!perception_->setCamera(c)) {
      DR_WARN_THROTTLE(5.0, "gate_perception_node: camera_info with bad intrinsics ignored (%dx%d fx %g fy %g cx %g cy %g)",
                        c.width, c.height, c.fx, c.fy, c.cx, c.cy);
      return;
    }
    have_info_ = true;
    ROS_INFO("gate_perception_node: camera from camera_info: %dx%d fx %.2f fy %.2f cx %.1f cy %.1f", c.width,
             c.height, c.fx, c.fy, c.cx, c.cy);
  }

  void onOdometry(const nav_msgs::Odometry& m) {
    stage_->odometry({fromMsg(m), covarianceFromMsg(m.pose.covariance)});  // the covariance checked by perception
  }

  void lookupBodyToCamera() {
    if (have_tf_) return;
    try {
      const auto tf = tf_buffer_->lookupTransform("uav/imu", "uav/camera/left", ros::Time(0));
      const Eigen::Isometry3d T = tf2::transformToEigen(tf);
      if (T.isApprox(defaultBodyToCamera(), 1e-9)) {  // keep the very numbers the batch racer uses
        have_tf_ = true;
        return;
      }
      if (!perception_->setBodyToCamera(T)) {
        DR_WARN_THROTTLE(5.0, "gate_perception_node: tf uav/imu -> uav/camera/left is not a finite rigid transform; "
                               "keeping the FlightGoggles default");
        return;
      }
      have_tf_ = true;
      ROS_INFO("gate_perception_node: body -> camera from tf");
    } catch (const tf2::TransformException&) {
      // fixed FlightGoggles value in use until tf has it
    }
  }

  void onBeacons(const drone_racing::IRMarkerArray& m) {
    lookupBodyToCamera();
    const double t = m.header.stamp.toSec();
    if (!stage_->haveOdometry()) {
      DR_WARN_THROTTLE(2.0, "gate_perception_node: no odometry yet, beacons ignored");
      return;
    }
    const uint64_t bad_before = perception_->stats().bad_pose_covariances;
    if (!stage_->beacons(t, markersFromMsg(m))) {
      DR_WARN_THROTTLE(2.0, "gate_perception_node: no odometry within %.1f s of the beacon stamp %.3f (latest %.3f), "
                       "beacons ignored", PerceptionStage::kMaxPoseGap, t, stage_->latestOdometry());
      return;
    }
    if (perception_->stats().bad_pose_covariances > bad_before)
      DR_WARN_THROTTLE(5.0, "gate_perception_node: /drone_racing/odometry pose covariance is not finite or has a "
                            "negative variance: beacons weighted by pixel_std alone");
    publish(m.header.stamp);
  }

  void publish(const ros::Time& stamp) {
    drone_racing::GateEstimateArray arr;
    arr.header.stamp = stamp;
    arr.header.frame_id = "world";
    visualization_msgs::MarkerArray viz;
    int id = 0;
    for (const GateEstimateView& e : stage_->gates()) {
      drone_racing::GateEstimate& g = arr.gates.emplace_back();
      g.name = e.name;
      g.center = toPoint(e.center);
      for (const auto& c : e.corners) g.corners.push_back(toPoint(c));
      g.accepted = e.accepted;
      g.uncertainty = e.uncertainty;
      g.rejected = e.rejected;
      g.last_update = e.last_update > 0 ? ros::Time(e.last_update) : ros::Time(0);

      const float grey = e.accepted > 0 ? 0.0f : 0.5f;  // green once measured, grey-green at nominal
      visualization_msgs::Marker& mk = viz.markers.emplace_back(worldMarker(
          "gate_estimates", id++, visualization_msgs::Marker::LINE_STRIP, 0.05, grey, 1.0f - grey, grey, 1.0f));
      mk.header.stamp = stamp;
      addOutline(e.corners, &mk);
    }
    lockstep_->publish(est_out_, arr);
    if (!lockstep_->enabled()) lockstep_->tickDone(stamp);
    marker_pub_.publish(viz);
  }

  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  ros::Subscriber tf_static_sub_;
  DropCounter vio_drops_{"gate_perception_node VIO gates"};
  std::unique_ptr<PerceptionStage> stage_;
  GatePerception* perception_ = nullptr;  // the stage's
  bool have_info_ = false, have_tf_ = false;
  std::unique_ptr<Lockstep> lockstep_;
  int est_out_ = 0;
  ros::Publisher marker_pub_;
  ros::Subscriber info_sub_;
};

}  // namespace dr

DR_NODE(GatePerceptionNode, GatePerceptionNodelet, gate_perception)
