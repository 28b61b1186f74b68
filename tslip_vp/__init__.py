"""tslip_vp: a running biped (TSLIP model with virtual point control) as ROS 2 nodes.

Subpackages are not imported here on purpose: ``tslip_vp.core`` must stay
importable without ROS, and the build must not import the ROS nodes.
"""

__version__ = "0.1.0"
