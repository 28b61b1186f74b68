"""ROS-free bag layer: rosbag2-layout MCAP bags from serialized CDR messages.

Works on type names, definition texts and CDR bytes; it never imports rclpy.
"""

from .errors import BagError
from .metadata import default_qos
from .msgdef import schema_text, type_hash
from .reader import Bag, Topic, open_bag, repair, repair_in_place
from .writer import BagWriter, check_new_bag

__all__ = ["Bag", "BagError", "BagWriter", "Topic", "check_new_bag", "default_qos", "open_bag",
           "repair", "repair_in_place", "schema_text", "type_hash"]
