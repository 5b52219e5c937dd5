cmake_minimum_required(VERSION 3.8)
project(sma_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TipDeflection.msg"
  "msg/WirePower.msg"
  "msg/VoltageCommand.msg"
  "msg/MpcDiagnostics.msg"
  "msg/ControllerSettings.msg"
  "msg/ShieldStatus.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)

if(BUILD_TESTING)
  find_package(ament_cmake_pytest REQUIRED)
  ament_add_pytest_test(test_messages_between_processes test/test_messages_between_processes.py
    TIMEOUT 180)
endif()
ament_package()
