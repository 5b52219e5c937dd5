<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sma_benchmarks</name>
  <version>0.1.0</version>
  <description>Benchmarks of the SMA beam nodes through real ROS graphs, run by `sma bench-graph`, `sma bench-flood` and `sma bench-shield`: the loop's latency against the bare rclpy floor, a sensor flood, the shield's trips.</description>
  <maintainer email="maintainers@sma-beam-mpc.org">sma-beam-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>sma_beam_model</exec_depend>
  <exec_depend>sma_common</exec_depend>
  <exec_depend>sma_interfaces</exec_depend>
  <exec_depend>sma_mpc_controller</exec_depend>
  <exec_depend>sma_plant_sim</exec_depend>
  <exec_depend>sma_hardware_bridge</exec_depend>
  <exec_depend>sma_live_view</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
