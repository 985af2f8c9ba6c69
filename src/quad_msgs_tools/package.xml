<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_msgs_tools</name>
  <version>0.1.0</version>
  <description>Conventions, message helpers, rosbag2 I/O, recorder, replay bridge and offline review for the quad damping suite.</description>
  <maintainer email="suspensions@example.org">quad damping suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every dependency is a rosdep key (docs/install.md). ROS packages are keyed by their
       package name; third-party Python modules by the key of rosdistro's
       rosdep/python.yaml. test/test_package_deps.py checks this list against the imports
       of quad_msgs_tools/ and test/. -->
  <build_depend>python3-setuptools</build_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- rosbags, mcap, lz4 and zstandard have no key in rosdistro's python.yaml: these are
       keys of the pip convention (python3-NAME-pip), defined in rosdep/quad_suite.yaml of
       this repository (add it to rosdep's sources, docs/install.md). -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-lz4-pip</exec_depend>
  <exec_depend>python3-zstandard-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
