"""The one exception type of the bag layer."""


class BagError(Exception):
    """A bag could not be written or read; the message is a sentence for a human."""
