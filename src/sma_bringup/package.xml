<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sma_bringup</name>
  <version>0.1.0</version>
  <description>Launch files and the composed executables (simulator or hardware bridge with the MPC in one process) of the SMA beam vibration controller.</description>
  <maintainer email="maintainers@sma-beam-mpc.org">sma-beam-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>sma_beam_model</exec_depend>
  <exec_depend>sma_mpc_controller</exec_depend>
  <exec_depend>sma_common</exec_depend>
  <exec_depend>sma_interfaces</exec_depend>
  <exec_depend>sma_plant_sim</exec_depend>
  <exec_depend>sma_hardware_bridge</exec_depend>
  <exec_depend>sma_recording</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>

  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>sma_testing</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
