<!-- The racer in FlightGoggles' place: race.launch sim:=flightgoggles (racing nodes only, realtime, pose from
     tf) against our simulator behind a stand-in that speaks FlightGoggles' message types and topics
     (flightgoggles_standin.test, clean_ends.test). -->
<launch>
  <arg name="results" default="/tmp/drone_racing_fg_standin_$(anon r).yaml"/>
  <arg name="nodelets" default="false"/>
  <arg name="course" default=""/>
  <arg name="exit_on_finish" default="false"/>  <!-- true: the simulator ends the launch after the race -->
  <!-- The simulated FlightGoggles (bridge and stand-in) is on the command path: at the racer's control path
       priority in realtime (race.launch's control_nice), so that a loaded machine does not delay commands in
       the simulator that the racer sent in time. -->
  <arg name="sim_nice" default="-10"/>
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
    <param name="nice" value="$(arg sim_nice)"/>
    <remap from="/uav/input/rateThrust" to="/standin/rateThrust"/>
    <remap from="/uav/camera/left/ir_beacons" to="/standin/ir_beacons"/>
    <remap from="/uav/ground_truth/odometry" to="/standin/ground_truth/odometry"/>
  </node>
  <node pkg="drone_racing" type="flightgoggles_standin.py" name="flightgoggles" output="screen"
        args="_nice:=$(arg sim_nice)"/>
</launch>
