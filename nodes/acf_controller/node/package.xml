<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>acf_controller_node</name>
  <version>0.1.0</version>
  <description>The flap controller node of acf-rotor: the higher-harmonic controller (identification of T, local controller of the paper's eqs. 15-16) from rotor/hub_harmonics to acf/flap_command.</description>
  <maintainer email="acf-rotor@example.org">acf-rotor developers</maintainer>
  <license>Apache-2.0</license>

  <!-- The node speaks DDS through ros2-client (pure Rust): its messages are the
       acf_msgs Rust crate, so acf_msgs is needed only by other ROS 2 peers. -->
  <exec_depend>acf_msgs</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
