<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sma_testing</name>
  <version>0.1.0</version>
  <description>What the SMA beam packages' tests share (a test dependency only): an rclpy graph of one test on its own context and domain, torn down however the test ends.</description>
  <maintainer email="maintainers@sma-beam-mpc.org">sma-beam-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-pytest</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
