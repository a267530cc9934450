"""Makes the ROS 2 wheels' libraries loadable: rclpy's C extensions find them through
LD_LIBRARY_PATH, which must be set before the process starts, so the first call re-executes
the script with it (and RMW_IMPLEMENTATION=rmw_fastrtps_cpp) set."""
import os
import sys


def reexec_with_ros_env():
    if os.environ.get("FARE_ROS2_ORACLE_ENV") == "1":
        return
    lib = os.path.join(sys.prefix, "lib")
    old = os.environ.get("LD_LIBRARY_PATH")
    env = dict(os.environ, FARE_ROS2_ORACLE_ENV="1", LD_LIBRARY_PATH=lib + (":" + old if old else ""))
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    os.execve(sys.executable, [sys.executable] + sys.argv, env)
