"""The physics core, gaits, tuner and sweeps import no ROS (they run on plain workers)."""
import subprocess
import sys


def test_core_gait_and_sweep_import_no_ros_module():
    code = ("import sys\n"
            "import tslip_vp.core.engine, tslip_vp.gait.tuner, tslip_vp.gait.sweep, tslip_vp.config\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
            "('rclpy', 'rosidl_parser', 'rosidl_runtime_py', 'rmw', 'ament_index_python', "
            "'tslip_vp_msgs', 'std_msgs', 'builtin_interfaces'))\n"
            "print(bad)\n"
            "sys.exit(1 if bad else 0)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
