<!-- The racing nodes and the simulator bridge as nodelets (race.launch nodelets:=true loads them into one
     manager). Each is the same class as the node's executable (src/nodes/<name>_node.cpp). -->
<library path="lib/libdrone_racing_nodes">
  <class name="drone_racing/SimBridge" type="dr::SimBridgeNodelet" base_class_type="nodelet::Nodelet">
    <description>FlightGoggles-style simulator bridge (sim_bridge_node)</description>
  </class>
  <class name="drone_racing/StateEstimator" type="dr::StateEstimatorNodelet" base_class_type="nodelet::Nodelet">
    <description>State estimator (state_estimator_node)</description>
  </class>
  <class name="drone_racing/GatePerception" type="dr::GatePerceptionNodelet" base_class_type="nodelet::Nodelet">
    <description>PnP gate perception (gate_perception_node)</description>
  </class>
  <class name="drone_racing/LongHorizonPlanner" type="dr::LongHorizonPlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>Long-horizon planner (long_horizon_planner_node)</description>
  </class>
  <class name="drone_racing/ShortHorizonPlanner" type="dr::ShortHorizonPlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>Short-horizon planner (short_horizon_planner_node)</description>
  </class>
  <class name="drone_racing/Controller" type="dr::ControllerNodelet" base_class_type="nodelet::Nodelet">
    <description>Controller (controller_node)</description>
  </class>
</library>
