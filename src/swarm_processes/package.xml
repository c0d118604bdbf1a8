<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>swarm_processes</name>
  <version>0.1.0</version>
  <description>Node executables as OS processes, stopped by PID; isolated ROS environments (used by the mission launcher and by the node and system tests).</description>
  <maintainer email="swarm-team@example.com">Swarm team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>swarm_contracts</exec_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
