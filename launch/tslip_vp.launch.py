"""One tslip_vp simulation: plant and controller (and recorder and markers when recording).

    ros2 launch tslip_vp tslip_vp.launch.py [scenario:=FILE] [namespace:=sim2]
        [transport:=lockstep|realtime] [record:=BAG] [markers:=true] [cpu:=N]

The node list is tslip_vp.ros.launch.simulation_nodes(), the same function bringup
(`./tslip-vp run`) starts its processes from; this file only turns it into launch_ros
Node actions. The nodes die with the launch process however it dies, as bringup's do
(ros/common.py die_with_parent: it is armed by the parent's PID in their environment):
seen without it, a SIGTERM or kill -9 of `ros2 launch` left both nodes running the
episode to its end.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from tslip_vp.config import default_scenario_path
from tslip_vp.ros.common import PARENT_ENV
from tslip_vp.ros.launch import simulation_nodes

ARGUMENTS = [
    ("scenario", str(default_scenario_path()),
     "scenario parameter file, an overlay on the default scenario"),
    ("namespace", "", "run the simulation under this namespace (e.g. sim2)"),
    ("transport", "lockstep", "the plant's transport.mode: lockstep | realtime"),
    ("record", "", "record the run into this bag folder (recorder and markers nodes)"),
    ("markers", "false", "also run the markers node (RViz / Foxglove) without recording"),
    ("cpu", "-1", "run the plant and the controller both on this CPU (transport.cpu; -1: "
     "wherever the scheduler puts them)"),
]


def _nodes(context):
    arg = lambda name: LaunchConfiguration(name).perform(context)  # noqa: E731
    specs = simulation_nodes(arg("scenario"), arg("namespace"), transport=arg("transport"),
                             record=arg("record") or None,
                             markers=arg("markers").lower() in ("true", "1", "yes", "on"),
                             cpu=int(arg("cpu")))
    # namespace '/' at the root: a fully specified node name, so launch_ros keys the
    # override dicts by the node's name and they win over every section of the file
    return [Node(package="tslip_vp", executable=s.executable, name=s.name,
                 namespace=s.namespace or "/", parameters=list(s.parameters),
                 remappings=list(s.remappings), output="screen",
                 additional_env={PARENT_ENV: str(os.getpid())})    # this launch process
            for s in specs]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(n, default_value=d, description=h) for n, d, h in ARGUMENTS]
        + [OpaqueFunction(function=_nodes)])
