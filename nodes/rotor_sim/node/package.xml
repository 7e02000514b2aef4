<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rotor_sim_node</name>
  <version>0.1.0</version>
  <description>The rotor simulator node of acf-rotor: elastic hingeless blade with a trailing-edge flap, quasisteady or RFA aerodynamics, uniform, linear or free-wake inflow, propulsive trim; publishes each revolution's samples, trim, /tf, the live view and telemetry, and flies the flap commands it receives.</description>
  <maintainer email="acf-rotor@example.org">acf-rotor developers</maintainer>
  <license>Apache-2.0</license>

  <!-- The node speaks DDS through ros2-client (pure Rust): its messages are the
       acf_msgs Rust crate, so acf_msgs is needed only by other ROS 2 peers. -->
  <exec_depend>acf_msgs</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
