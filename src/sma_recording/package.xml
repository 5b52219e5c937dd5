<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sma_recording</name>
  <version>0.1.0</version>
  <description>The recorder node and the MCAP bags of an SMA beam run: writing (CRCs, compression, recorded settings), reading, recovery of an unfinished bag, and playback.</description>
  <maintainer email="maintainers@sma-beam-mpc.org">sma-beam-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>sma_beam_model</exec_depend>
  <exec_depend>sma_common</exec_depend>
  <exec_depend>sma_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <!-- rosbags, mcap, zstandard: from requirements/python.txt (pip) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
