<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hub_analyzer_node</name>
  <version>0.1.0</version>
  <description>The hub-load harmonic analyser node of acf-rotor: the Nb/rev harmonics of the hub loads of each revolution (rotor/revolution to rotor/hub_harmonics).</description>
  <maintainer email="acf-rotor@example.org">acf-rotor developers</maintainer>
  <license>Apache-2.0</license>

  <!-- The node speaks DDS through ros2-client (pure Rust): its messages are the
       acf_msgs Rust crate, so acf_msgs is needed only by other ROS 2 peers. -->
  <exec_depend>acf_msgs</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
