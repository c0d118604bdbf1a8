cmake_minimum_required(VERSION 3.8)
project(swarm_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/UavState.msg"
  "msg/NeighbourInfo.msg"
  "msg/Tick.msg"
  "msg/TickAck.msg"
  "msg/Rollback.msg"
  "msg/UavLost.msg"
  "msg/Waypoint.msg"
  "msg/Route.msg"
  "msg/MissionPlan.msg"
  "msg/ParetoPoint.msg"
  "msg/MeasuresOfMerit.msg"
  "msg/Threat.msg"
  "msg/GridInfo.msg"
  "msg/PlannerAnnounce.msg"
  "msg/TargetOutcome.msg"
  "msg/TripletFront.msg"
  "msg/MissionResult.msg"
  "msg/TripletJob.msg"
  "msg/TripletSolution.msg"
  "msg/Checkpoint.msg"
  "msg/CheckpointRequest.msg"
  "msg/ProcessStatus.msg"
  "srv/GetTerrain.srv"
  "srv/QueryVisibility.srv"
  "action/PlanTriplet.action"
  "action/PlanTriplets.action"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
