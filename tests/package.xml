<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sma_system_tests</name>
  <version>0.1.0</version>
  <description>System tests across the sma packages (the real executables in a real ROS graph), and the workspace's lint and typing checks.</description>
  <maintainer email="maintainers@sma-beam-mpc.org">sma-beam-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <test_depend>sma_interfaces</test_depend>
  <test_depend>sma_beam_model</test_depend>
  <test_depend>sma_bringup</test_depend>
  <test_depend>sma_recording</test_depend>
  <test_depend>sma_cli</test_depend>
  <test_depend>sma_benchmarks</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>sma_testing</test_depend>
  <test_depend>sma_common</test_depend>
  <test_depend>sma_mpc_controller</test_depend>
  <test_depend>sma_hardware_bridge</test_depend>
  <test_depend>sma_live_view</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
