"""ROS-free bag layer: rosbag2-layout MCAP bags from serialized CDR messages.

Works on type names, definition texts and CDR bytes; it never imports rclpy.
"""

from .errors import BagError
from .metadata import default_qos
from .msgdef import schema_text, type_hash
from .reader import Bag, Topic, open_bag, repair
from .writer import BagWriter

__all__ = ["Bag", "BagError", "BagWriter", "Topic", "default_qos", "open_bag", "repair",
           "schema_text", "type_hash"]
