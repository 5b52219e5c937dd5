<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sma_plant_sim</name>
  <version>0.1.0</version>
  <description>The plant simulator node: the SMA-actuated beam of a scenario (linear eq. 29 or physical Joule heating), in lockstep with the controller on /clock or in real time.</description>
  <maintainer email="maintainers@sma-beam-mpc.org">sma-beam-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>sma_beam_model</exec_depend>
  <exec_depend>sma_common</exec_depend>
  <exec_depend>sma_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>sma_testing</test_depend>
  <test_depend>sma_mpc_controller</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
