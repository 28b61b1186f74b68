"""ROS-free TSLIP + VP physics and control core. Conventions: CONVENTIONS.md."""
