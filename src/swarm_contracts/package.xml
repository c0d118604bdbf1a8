<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>swarm_contracts</name>
  <version>0.1.0</version>
  <description>The contracts between the mission's processes: every topic, service, action and node name, every QoS profile, the ProcessStatus events, the exit statuses, the schedule names and the shared time-outs.</description>
  <maintainer email="swarm-team@example.com">Swarm team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>swarm_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
