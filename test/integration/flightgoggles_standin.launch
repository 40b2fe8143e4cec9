<!-- The racer in FlightGoggles' place: race.launch sim:=flightgoggles (racing nodes only, realtime, pose from
     tf) against our simulator behind a stand-in that speaks FlightGoggles' message types and topics
     (flightgoggles_standin.test, clean_ends.test). -->
<launch>
  <arg name="results" default="/tmp/drone_racing_fg_standin_$(anon r).yaml"/>
  <arg name="nodelets" default="false"/>
  <arg name="course" default=""/>
  <arg name="exit_on_finish" default="false"/>  <!-- true: the simulator ends the launch after the race -->
  <include file="$(find drone_racing)/launch/race.launch">
    <arg name="sim" value="flightgoggles"/>
    <arg name="pacing" value="realtime"/>
    <arg name="nodelets" value="$(arg nodelets)"/>
  </include>
  <!-- the simulated FlightGoggles: our bridge in realtime, its typed topics moved behind the stand-in -->
  <node pkg="drone_racing" type="sim_bridge_node" name="sim_bridge" output="screen" required="$(arg exit_on_finish)">
    <param name="vehicle" value="$(find drone_racing)/config/vehicle/flightgoggles.yaml"/>
    <param name="course" value="$(arg course)"/>
    <param name="gates" value="seed"/>
    <param name="seed" value="0"/>
    <param name="pacing" value="realtime"/>
    <param name="results" value="$(arg results)"/>
    <param name="exit_on_finish" value="$(arg exit_on_finish)"/>
    <remap from="/uav/input/rateThrust" to="/standin/rateThrust"/>
    <remap from="/uav/camera/left/ir_beacons" to="/standin/ir_beacons"/>
    <remap from="/uav/ground_truth/odometry" to="/standin/ground_truth/odometry"/>
  </node>
  <node pkg="drone_racing" type="flightgoggles_standin.py" name="flightgoggles" output="screen"/>
</launch>
