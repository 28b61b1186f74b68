"""ROS 2 nodes of tslip_vp: plant, controller (and, later, recorder and player).

Transport only: the physics and the control laws are tslip_vp.core's. The
topic contract is written down in msg_defs/tslip_vp_msgs/CONTRACT.md.
"""
