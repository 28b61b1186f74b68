<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tslip_vp</name>
  <version>0.1.0</version>
  <description>Running biped simulation: TSLIP model with virtual point (VP) control, as ROS 2 plant, controller, recorder, player and markers nodes, with a launch file.</description>
  <maintainer email="tslip_vp@example.com">tslip_vp maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- ROS packages the nodes, the bag code and the launch file import -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>tslip_vp_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2launch</exec_depend>

  <!-- Python packages with a rosdep key -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <!-- No rosdep key (README.md, "In a ROS workspace", installs them with pip):
       mcap, mcap-ros2-support, zstandard (bags), cma (tuner), dask[distributed] (sweeps);
       tests: rosbags (an independent bag reader) -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
