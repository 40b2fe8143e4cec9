<!-- The built-in controllers and planners as plugins (include/drone_racing/plugins.h): the same code the
     nodes run when no *_plugin is given. -->
<library path="lib/libdrone_racing_plugins">
  <class name="drone_racing/GeometricController" type="dr::GeometricControllerPlugin" base_class_type="drone_racing::ControllerPlugin">
    <description>Geometric (Mellinger / Lee) controller, config/controller.yaml section geometric</description>
  </class>
  <class name="drone_racing/SmallAngleController" type="dr::SmallAngleControllerPlugin" base_class_type="drone_racing::ControllerPlugin">
    <description>Small-angle controller linearised at hover, config/controller.yaml section small_angle</description>
  </class>
  <class name="drone_racing/MinSnapShortHorizon" type="dr::MinSnapShortHorizonPlugin" base_class_type="drone_racing::ShortHorizonPlugin">
    <description>The thesis's minimum-snap short horizon</description>
  </class>
  <class name="drone_racing/MinAccelerationLongHorizon" type="dr::MinAccelerationLongHorizonPlugin" base_class_type="drone_racing::LongHorizonPlugin">
    <description>The thesis's minimum-acceleration long horizon with the gate sequencer</description>
  </class>
</library>
