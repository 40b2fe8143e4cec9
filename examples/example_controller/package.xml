<?xml version="1.0"?>
<package format="2">
  <name>drone_racing_example_controller</name>
  <version>0.1.0</version>
  <description>
    An example of bringing your own controller to drone_racing: a compact PD + geometric attitude law
    loaded with pluginlib (race.launch controller_plugin:=drone_racing_example_controller/PdController).
  </description>
  <maintainer email="dev@drone-racing.local">drone_racing developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>drone_racing</depend>
  <depend>pluginlib</depend>
  <depend>roscpp</depend>
  <export>
    <drone_racing plugin="${prefix}/plugins.xml"/>
  </export>
</package>
