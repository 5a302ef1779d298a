# The ROS 2 message definitions a JointTrajectory is made of (rosidl .msg syntax, comments
# dropped), as published in ros2/common_interfaces (trajectory_msgs, std_msgs) and
# ros2/rcl_interfaces (builtin_interfaces). ROS is not installable here: tests/test_ros.py reads
# this file and checks the YAML export against it the way `ros2 topic pub` fills a message
# (rosidl_runtime_py.set_message_fields: every key a field, every value of the field's type).

=== trajectory_msgs/msg/JointTrajectory
std_msgs/Header header
string[] joint_names
JointTrajectoryPoint[] points

=== trajectory_msgs/msg/JointTrajectoryPoint
float64[] positions
float64[] velocities
float64[] accelerations
float64[] effort
builtin_interfaces/Duration time_from_start

=== std_msgs/msg/Header
builtin_interfaces/Time stamp
string frame_id

=== builtin_interfaces/msg/Time
int32 sec
uint32 nanosec

=== builtin_interfaces/msg/Duration
int32 sec
uint32 nanosec
