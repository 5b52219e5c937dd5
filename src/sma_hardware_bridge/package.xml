<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sma_hardware_bridge</name>
  <version>0.1.0</version>
  <description>The hardware bridge: a lifecycle node that drives a real rig (UDP real-time target or serial line; NI-DAQmx to come) with the simulator's topics, behind a shield that trusts neither the controller nor the device; and the virtual rig that tests it over a real socket and a pseudo-terminal.</description>
  <maintainer email="maintainers@sma-beam-mpc.org">sma-beam-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>sma_beam_model</exec_depend>
  <exec_depend>sma_common</exec_depend>
  <exec_depend>sma_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-serial</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>sma_testing</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
