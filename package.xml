<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fatigue_dhm_ros</name>
  <version>0.1.0</version>
  <description>Fatigue-induced movement variability of a digital human model: LQP whole-body control, strength and three-compartment fatigue models, Pinocchio physics, as ROS 2 nodes with rosbag2 recording and analysis.</description>
  <maintainer email="maintainers@fatigue-dhm-ros.invalid">fatigue_dhm_ros maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- ROS 2 packages (Jazzy binaries) -->
  <depend>rclpy</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2_msgs</depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- ros-jazzy-pinocchio; the package uses the pinocchio >= 4.1 API (docs/guide/install.md) -->
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>proxsuite</exec_depend>

  <!-- rosdep keys of ros/rosdistro (rosdep/python.yaml) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-qpsolvers-pip</exec_depend>
  <exec_depend>quadprog-pip</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <!-- pip keys rosdistro lacks: defined in rosdep/fatigue_dhm_ros.yaml (docs/guide/install.md: add it to rosdep's sources) -->
  <exec_depend>python3-daqp-pip</exec_depend>
  <exec_depend>python3-osqp-pip</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-zstandard-pip</exec_depend>
  <exec_depend>python3-ray-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-mujoco-pip</test_depend>
  <test_depend>python3-colcon-common-extensions</test_depend>
  <test_depend>python3-opensim-pip</test_depend>
  <test_depend>python3-ruff-pip</test_depend>
  <!-- to build native/, the compiled step core the tests compare (docs/reference/compiled-core.md) -->
  <test_depend>python3-nanobind-pip</test_depend>
  <test_depend>python3-scikit-build-core-pip</test_depend>
  <test_depend>cmeel-eigen-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
