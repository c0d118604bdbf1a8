<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sim_clock</name>
  <version>0.1.0</version>
  <description>Sim clock: /clock and the tick/ack synchronisation protocol.</description>
  <maintainer email="swarm-team@example.com">Swarm team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>swarm_contracts</exec_depend>
  <exec_depend>swarm_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <test_depend>swarm_processes</test_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
