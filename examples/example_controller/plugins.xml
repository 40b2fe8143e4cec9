<library path="lib/libdrone_racing_example_controller">
  <class name="drone_racing_example_controller/PdController" type="example_controller::PdController"
         base_class_type="drone_racing::ControllerPlugin">
    <description>PD on position + drag feed-forward, geometric attitude error, flatness body-rate feed-forward</description>
  </class>
</library>
