cmake_minimum_required(VERSION 3.8)
project(swarm_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
# The project's nodes are Python: they need the C type supports (and the Python module) only.
# OFF leaves out the C++ type supports, about a third of this package's compile units (make
# setup builds so); a colcon build of your own gets them all, for C++ nodes of yours.
option(SWARM_MSGS_CPP "generate the C++ type supports too" ON)
if(NOT SWARM_MSGS_CPP)
  list(FILTER AMENT_EXTENSIONS_rosidl_generate_idl_interfaces EXCLUDE
       REGEX "^rosidl_typesupport(_fastrtps|_introspection)?_cpp:")
endif()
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
