<!-- The full race: simulator bridge + every racing node, on sim time.
     roslaunch drone_racing race.launch [seed:=3] [controller:=small_angle] [rviz:=true] ... -->
<launch>
  <!-- FlightGoggles' AlphaPilot files (never copied here): this folder, else $DR_ALPHAPILOT_DATA, else ../shared/alphapilot -->
  <arg name="alphapilot_data" default=""/>
  <!-- The course: a course file (config/courses/; docs/results.md "Courses"); default the AlphaPilot final course.
       challenge:= / nominal:= give FlightGoggles' pair of files instead. -->
  <arg name="course" default=""/>      <!-- default: config/courses/alphapilot_final.yaml -->
  <arg name="challenge" default=""/>   <!-- default: <alphapilot_data>/challenge_final.yaml -->
  <arg name="nominal"   default=""/>   <!-- default: <alphapilot_data>/nominal_gate_locations.yaml -->
  <!-- true gates: seed | locations | perturbation | nominal -->
  <arg name="gates"     default="seed"/>
  <arg name="seed"      default="0"/>
  <arg name="gates_file" default=""/>   <!-- absolute, or inside alphapilot_data (e.g. testvectors/gate_locations_1.yaml) -->
  <arg name="vehicle"   default="$(find drone_racing)/config/vehicle/flightgoggles.yaml"/>
  <arg name="profile"   default="$(find drone_racing)/config/profiles/generalist.yaml"/>  <!-- planner profile: config/profiles/ -->
  <arg name="controller" default="geometric"/>          <!-- geometric | small_angle -->
  <!-- Bring your own (README "Bring your own controller"): pluginlib types pkg/Class of the base classes in
       drone_racing/plugins.h; "" = the built-in ones (also registered: drone_racing/GeometricController,
       drone_racing/SmallAngleController, drone_racing/MinSnapShortHorizon, drone_racing/MinAccelerationLongHorizon). -->
  <arg name="controller_plugin" default=""/>
  <arg name="short_horizon_plugin" default=""/>
  <arg name="long_horizon_plugin" default=""/>
  <arg name="estimator" default="pose_differencing"/>    <!-- pose_differencing | ekf | vio (no ground truth) -->
  <arg name="pacing"    default="lockstep"/>             <!-- lockstep | realtime -->
  <arg name="linger"    default="0.5"/>                  <!-- s the race goes on after the finish, the racer flying -->
  <arg name="controller_config" default="$(find drone_racing)/config/controller.yaml"/>
  <arg name="perception_config" default="$(find drone_racing)/config/perception.yaml"/>
  <arg name="estimator_config"  default="$(find drone_racing)/config/estimator.yaml"/>
  <!-- Every racing node is required: one that dies (or refuses its config) ends the race, and
       results.yaml names it (nodes:, lost_nodes:). None is respawned: the perception and long-horizon
       nodes hold the race's progress (gate estimates, next gate), and a respawned estimator or controller
       would re-arm mid-flight; a lost node is a failed race, reported, not hidden. -->
  <!-- Lockstep: 0 = as fast as the chain allows (default), > 0 paces it (1 = watch in rviz at real speed).
       Realtime: the factor (> 0), default 1. -->
  <arg name="real_time_factor" default="$(eval '0' if pacing == 'lockstep' else '1.0')"/>
  <!-- nodelets:=true: the bridge and the racing nodes as nodelets in one manager (race_manager), messages
       passed in-process without serialisation; the same classes and the same lockstep race. -->
  <arg name="nodelets" default="false"/>
  <arg name="manager" default="race_manager"/>
  <!-- Worker threads of the manager: the race is the same with any number (race_nodelets.test). Two are as fast
       as one in lockstep (4 and 8 are slower: the chain runs one node at a time, docs/results.md), and in realtime
       a slow callback of one node (a planner's) does not hold the control path up. -->
  <arg name="manager_threads" default="2"/>
  <!-- launch-prefix of the manager: a debugger, or the ThreadSanitizer runtime (scripts/sanitize.sh) -->
  <arg name="manager_prefix" default=""/>
  <!-- Scheduling of the control path (sim_bridge, state_estimator, short_horizon_planner, controller) as
       processes: nice -10 in realtime pacing, where it has a deadline (raising a priority needs root or
       CAP_SYS_NICE: without it each logs a warning and runs at nice 0); control_realtime_priority > 0:
       SCHED_FIFO at that priority instead (root or RLIMIT_RTPRIO). Perception and the long horizon:
       planning_nice, -5 in realtime (below the control path, above the machine's other work). Nodelets: their
       manager's scheduling (not set). docs/results.md "Under overload". -->
  <arg name="control_nice" default="$(eval -10 if pacing == 'realtime' else 0)"/>
  <arg name="planning_nice" default="$(eval -5 if pacing == 'realtime' else 0)"/>
  <arg name="control_realtime_priority" default="0"/>
  <arg name="control_decimation" default="4"/>           <!-- controller every 4th IMU step: 240 Hz -->
  <arg name="rviz"      default="false"/>
  <arg name="record"    default="false"/>
  <arg name="bag"       default="$(env HOME)/.ros/race.bag"/>
  <arg name="results"   default="$(env HOME)/.ros/race_results.yaml"/>
  <arg name="exit_on_finish" default="true"/>
  <arg name="noise_seed" default="$(eval int(arg('seed')) + 1)"/>  <!-- the batch racer's: noise seed = seed + 1 -->
  <arg name="pixel_noise" default="0.0"/>   <!-- px, beacon pixel noise (FlightGoggles: 0) -->
  <arg name="dropout" default="0.0"/>       <!-- probability a beacon is not reported -->
  <arg name="max_sim_time" default="0.0"/>  <!-- s; end the race (interrupted) at this sim time; 0 = the challenge timeout -->
  <!-- The simulator: ours (sim_bridge) | flightgoggles (FlightGoggles runs it: no sim_bridge, the racing
       nodes read FlightGoggles' interfaces, realtime on its clock) | none (another host runs it).
       A two-host race starts racer:=false on the simulator's host and sim:=none on the racer's
       (docs/design.md "Network exposure"). -->
  <arg name="sim"   default="ours"/>
  <arg name="racer" default="true"/>
  <arg name="pose_source" default="$(eval 'tf' if sim == 'flightgoggles' else 'odometry')"/>  <!-- FlightGoggles has no ground-truth odometry topic: tf world -> uav/imu -->

  <param name="use_sim_time" value="true"/>
  <!-- FlightGoggles paces by its own clock: the racing nodes then run as in realtime pacing. -->
  <arg name="lockstep" value="$(eval pacing == 'lockstep' and sim != 'flightgoggles')"/>

  <!-- The manager. Its nodelets are loaded with no bond (nodelet load ... no-bond): nodelet 1.10's manager aborts
       when it shuts down with a bond still up (boost::lock_error from Bond::~Bond, ros/nodelet_core#99), and a
       loader process that ends ends the launch anyway (required). -->
  <node if="$(arg nodelets)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true"
        launch-prefix="$(arg manager_prefix)">
    <param name="num_worker_threads" value="$(arg manager_threads)"/>
  </node>

  <group if="$(eval sim == 'ours')">
    <node pkg="$(eval 'nodelet' if nodelets else 'drone_racing')" type="$(eval 'nodelet' if nodelets else 'sim_bridge_node')"
          args="$(eval 'load drone_racing/SimBridge ' + manager + ' --no-bond' if nodelets else '')" name="sim_bridge" output="screen" required="$(arg exit_on_finish)">
      <param name="nice" value="$(arg control_nice)"/>
      <param name="realtime_priority" value="$(arg control_realtime_priority)"/>
      <param name="vehicle" value="$(arg vehicle)"/>
      <param name="alphapilot_data" value="$(arg alphapilot_data)"/>
      <param name="course" value="$(arg course)"/>
      <param name="challenge" value="$(arg challenge)"/>
      <param name="nominal" value="$(arg nominal)"/>
      <param name="gates" value="$(arg gates)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="gates_file" value="$(arg gates_file)"/>
      <param name="pacing" value="$(arg pacing)"/>
      <!-- the nodes in the lockstep chain (watched in both pacings: /diagnostics, results.yaml) -->
      <rosparam param="lockstep_nodes">[state_estimator, gate_perception, long_horizon_planner, short_horizon_planner, controller]</rosparam>
      <rosparam if="$(arg record)" param="lockstep_followers">[race_recorder]</rosparam>
      <param name="real_time_factor" value="$(arg real_time_factor)"/>
      <param name="control_period_steps" value="$(arg control_decimation)"/>
      <param name="results" value="$(arg results)"/>
      <param name="exit_on_finish" value="$(arg exit_on_finish)"/>
      <param name="noise_seed" value="$(arg noise_seed)"/>
      <!-- noisy delayed pose sensor (/uav/sensors/pose) for estimator:=ekf -->
      <param name="pose_sensor" value="$(arg estimator_config)"/>
      <param name="pixel_noise_std" value="$(arg pixel_noise)"/>
      <param name="dropout_probability" value="$(arg dropout)"/>
      <param name="max_sim_time" value="$(arg max_sim_time)"/>
      <param name="linger" value="$(arg linger)"/>
    </node>
  </group>

  <group if="$(arg racer)">
    <node pkg="$(eval 'nodelet' if nodelets else 'drone_racing')" type="$(eval 'nodelet' if nodelets else 'state_estimator_node')"
          args="$(eval 'load drone_racing/StateEstimator ' + manager + ' --no-bond' if nodelets else '')" name="state_estimator" output="screen" required="true">
      <param name="nice" value="$(arg control_nice)"/>
      <param name="realtime_priority" value="$(arg control_realtime_priority)"/>
      <remap if="$(eval nodelets and lockstep)" from="/clock" to="/drone_racing/loader_clock"/>  <!-- the loader process needs no clock -->
      <param name="lockstep" value="$(arg lockstep)"/>
      <param name="mode" value="$(arg estimator)"/>
      <param name="pose_source" value="$(arg pose_source)"/>
      <param name="config" value="$(arg estimator_config)"/>
      <param name="vehicle" value="$(arg vehicle)"/>
    </node>

    <node pkg="$(eval 'nodelet' if nodelets else 'drone_racing')" type="$(eval 'nodelet' if nodelets else 'gate_perception_node')"
          args="$(eval 'load drone_racing/GatePerception ' + manager + ' --no-bond' if nodelets else '')" name="gate_perception" output="screen" required="true">
      <remap if="$(eval nodelets and lockstep)" from="/clock" to="/drone_racing/loader_clock"/>  <!-- the loader process needs no clock -->
      <param name="lockstep" value="$(arg lockstep)"/>
      <param name="nice" value="$(arg planning_nice)"/>
      <param name="config" value="$(arg perception_config)"/>
      <param name="vehicle" value="$(arg vehicle)"/>
      <!-- estimator:=vio: the gates are the estimator's (estimated jointly with the drone) -->
      <param name="source" value="$(eval 'vio' if arg('estimator') == 'vio' else 'beacons')"/>
    </node>

    <node pkg="$(eval 'nodelet' if nodelets else 'drone_racing')" type="$(eval 'nodelet' if nodelets else 'long_horizon_planner_node')"
          args="$(eval 'load drone_racing/LongHorizonPlanner ' + manager + ' --no-bond' if nodelets else '')" name="long_horizon_planner" output="screen" required="true">
      <remap if="$(eval nodelets and lockstep)" from="/clock" to="/drone_racing/loader_clock"/>  <!-- the loader process needs no clock -->
      <param name="lockstep" value="$(arg lockstep)"/>
      <param name="nice" value="$(arg planning_nice)"/>
      <param name="plugin" value="$(arg long_horizon_plugin)"/>
      <param name="profile" value="$(arg profile)"/>
      <param name="vehicle" value="$(arg vehicle)"/>
    </node>

    <node pkg="$(eval 'nodelet' if nodelets else 'drone_racing')" type="$(eval 'nodelet' if nodelets else 'short_horizon_planner_node')"
          args="$(eval 'load drone_racing/ShortHorizonPlanner ' + manager + ' --no-bond' if nodelets else '')" name="short_horizon_planner" output="screen" required="true">
      <param name="nice" value="$(arg control_nice)"/>
      <param name="realtime_priority" value="$(arg control_realtime_priority)"/>
      <remap if="$(eval nodelets and lockstep)" from="/clock" to="/drone_racing/loader_clock"/>  <!-- the loader process needs no clock -->
      <param name="lockstep" value="$(arg lockstep)"/>
      <param name="plugin" value="$(arg short_horizon_plugin)"/>
      <param name="profile" value="$(arg profile)"/>
      <param name="vehicle" value="$(arg vehicle)"/>
      <param name="decimation" value="$(arg control_decimation)"/>
    </node>

    <node pkg="$(eval 'nodelet' if nodelets else 'drone_racing')" type="$(eval 'nodelet' if nodelets else 'controller_node')"
          args="$(eval 'load drone_racing/Controller ' + manager + ' --no-bond' if nodelets else '')" name="controller" output="screen" required="true">
      <param name="nice" value="$(arg control_nice)"/>
      <param name="realtime_priority" value="$(arg control_realtime_priority)"/>
      <remap if="$(eval nodelets and lockstep)" from="/clock" to="/drone_racing/loader_clock"/>  <!-- the loader process needs no clock -->
      <param name="lockstep" value="$(arg lockstep)"/>
      <param name="controller" value="$(arg controller)"/>
      <param name="plugin" value="$(arg controller_plugin)"/>
      <param name="config" value="$(arg controller_config)"/>
      <param name="vehicle" value="$(arg vehicle)"/>
      <param name="decimation" value="$(arg control_decimation)"/>
    </node>
  </group>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find drone_racing)/config/race.rviz"/>
  <node if="$(arg rviz)" pkg="drone_racing" type="trail_markers.py" name="trail_markers" output="screen"/>
  <!-- record:=true: race_recorder, the last node of the lockstep chain (the simulator waits for it), so a
       lockstep bag holds every message of its topics (~topics; default: clock, tf, truth, IMU, beacons,
       estimator odometry, gate estimates, both trajectories' outputs, commands, race status). -->
  <node if="$(arg record)" pkg="drone_racing" type="race_recorder_node" name="race_recorder" output="screen"
        required="true">
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="bag" value="$(arg bag)"/>
  </node>
</launch>
