<!-- The full race (race.launch, every argument passed through) plus the latency probe:
     roslaunch drone_racing latency.launch [out:=/tmp/latency.yaml] [raw:=/tmp/latency.csv] [pacing:=realtime] [seed:=3] ...
     The probe prints and writes (~out) arrival-to-arrival latencies when the race finishes. -->
<launch>
  <arg name="out" default="$(env HOME)/.ros/latency.yaml"/>
  <arg name="raw" default=""/>  <!-- optional CSV of every arrival (topic,stamp_ns,wall_ns) -->
  <!-- e.g. probe_prefix:="chrt -f 10": the probe at real-time priority stamps arrivals as they come,
       not when the 2 loaded cores next schedule it (it costs the nodes only a few us per message) -->
  <arg name="probe_prefix" default=""/>
  <include file="$(find drone_racing)/launch/race.launch" pass_all_args="true"/>
  <node pkg="drone_racing" type="latency_probe_node" name="latency_probe" output="screen"
        launch-prefix="$(arg probe_prefix)">
    <param name="out" value="$(arg out)"/>
    <param name="raw" value="$(arg raw)"/>
  </node>
</launch>
