cmake_minimum_required(VERSION 3.8)
project(acf_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/RevolutionSamples.msg"
  "msg/HubHarmonics.msg"
  "msg/FlapCommand.msg"
  "msg/TrimState.msg"
  "msg/ControllerStatus.msg"
  "msg/RotorState.msg"
  "msg/Telemetry.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
