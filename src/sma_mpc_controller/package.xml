<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sma_mpc_controller</name>
  <version>0.1.0</version>
  <description>The thermally constrained MPC of the SMA beam: QP assembly, solver back ends (DAQP, OSQP, a quadprog reference), state estimation, the safety layer, and the lifecycle MPC node.</description>
  <maintainer email="maintainers@sma-beam-mpc.org">sma-beam-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>sma_beam_model</exec_depend>
  <exec_depend>sma_common</exec_depend>
  <exec_depend>sma_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- daqp, osqp, quadprog: from requirements/python.txt (pip); no rosdep keys for them -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>sma_testing</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
