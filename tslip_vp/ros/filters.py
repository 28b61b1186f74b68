"""Content-filtered subscriptions and subscriptions no executor sees (run identity, floods).

A flood of commands that the plant's Python has to take one by one delays the bound
controller's commands behind it (one reader queue, first in first out): at a few thousand
messages per second a lockstep run stalls. So the plant filters by identity inside DDS:
its command subscriptions are content-filtered topics (DDS-SQL, evaluated by Fast DDS on
the writer's side or in its receive thread, never in Python) that pass only the bound
controller's commands; the strangers' commands reach it through a second, inverse filter
on a subscription that no executor waits on, which the plant drains at a bounded rate to
count and refuse them (CONTRACT.md, "Run identity").

Jazzy's rclpy has no content-filter API (it came in later distributions); rcl has, and this
calls it through ctypes on the rcl_subscription_t that an rclpy subscription wraps. Where
the RMW has no content filtering (e.g. Cyclone DDS) `set_filter` returns False and the
nodes' own identity checks (two integer compares per message) are all there is.
"""
from __future__ import annotations

import ctypes
from typing import List, Sequence

U64_MAX = 2 ** 64 - 1


class _Allocator(ctypes.Structure):
    _fields_ = [("allocate", ctypes.c_void_p), ("deallocate", ctypes.c_void_p),
                ("reallocate", ctypes.c_void_p), ("zero_allocate", ctypes.c_void_p),
                ("state", ctypes.c_void_p)]


class _StringArray(ctypes.Structure):            # rcutils_string_array_t
    _fields_ = [("size", ctypes.c_size_t), ("data", ctypes.POINTER(ctypes.c_char_p)),
                ("allocator", _Allocator)]


class _FilterOptions(ctypes.Structure):          # rcl_subscription_content_filter_options_t
    _fields_ = [("filter_expression", ctypes.c_char_p),
                ("expression_parameters", _StringArray)]


_RCL = None


def _rcl():
    global _RCL
    if _RCL is None:
        try:
            lib = ctypes.CDLL("librcl.so")
            lib.rcl_get_zero_initialized_subscription_content_filter_options.restype = \
                _FilterOptions
            lib.rcl_subscription_content_filter_options_init.argtypes = [
                ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t,
                ctypes.POINTER(ctypes.c_char_p), ctypes.POINTER(_FilterOptions)]
            lib.rcl_subscription_set_content_filter.argtypes = [
                ctypes.c_void_p, ctypes.POINTER(_FilterOptions)]
            lib.rcl_subscription_content_filter_options_fini.argtypes = [
                ctypes.c_void_p, ctypes.POINTER(_FilterOptions)]
            lib.reset_error = ctypes.CDLL("librcutils.so").rcutils_reset_error
            _RCL = lib
        except (OSError, AttributeError):
            _RCL = False
    return _RCL


def set_filter(handle, expression: str, parameters: Sequence[object]) -> bool:
    """Make a subscription pass only the samples for which the DDS-SQL `expression` holds
    (%0, %1, ... are `parameters`). The first call on a subscription re-creates its DDS
    reader (call it before anything is matched); later calls only change the filter.
    handle: an rclpy Subscription's handle, or a raw rclpy subscription object."""
    lib = _rcl()
    if not lib:
        return False
    ptr = ctypes.c_void_p(handle.pointer)
    opts = lib.rcl_get_zero_initialized_subscription_content_filter_options()
    args = (ctypes.c_char_p * max(1, len(parameters)))(*[str(p).encode() for p in parameters])
    if lib.rcl_subscription_content_filter_options_init(ptr, expression.encode(),
                                                        len(parameters), args,
                                                        ctypes.byref(opts)) != 0:
        lib.reset_error()
        return False
    ok = lib.rcl_subscription_set_content_filter(ptr, ctypes.byref(opts)) == 0
    lib.rcl_subscription_content_filter_options_fini(ptr, ctypes.byref(opts))
    if not ok:
        lib.reset_error()
    return ok


# Commands of one controller of one run: before a controller is bound, (run_id, 1, U64_MAX)
# passes every controller of the run; after, (run_id, id, id) only the bound one.
IDENTITY = "run_id = %0 AND controller_id BETWEEN %1 AND %2"
NOT_IDENTITY = "run_id <> %0 OR controller_id NOT BETWEEN %1 AND %2"
# Messages of one run: (1, U64_MAX) every run, (run_id, run_id) one.
RUN = "run_id BETWEEN %0 AND %1"


def matched_events(publishers) -> list:
    """Handles that count every reader each publisher matches from now on (Fast DDS's
    publication-matched status, taken without a wait set); [] where the RMW has none."""
    from rclpy.event_handler import QoSPublisherEventType
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
    out = []
    try:
        for pub in publishers:
            with pub.handle:
                out.append(_rclpy.EventHandle(pub.handle,
                                              QoSPublisherEventType.RCL_PUBLISHER_MATCHED))
    except Exception:                 # UnsupportedEventTypeError or an RMW's own
        return []
    return out


def new_matches(events) -> int:
    """Readers matched (counting re-matches and ones gone since) since the last call."""
    return sum(ev.take_event().total_count_change for ev in events)


class HiddenSubscription:
    """A subscription no executor waits on (it is not registered with the node): its
    owner takes from it when it chooses, as raw CDR bytes."""

    def __init__(self, node, msg_type, topic: str, qos):
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        self.msg_type = msg_type
        self.topic = node.resolve_topic_name(topic)
        with node.handle:
            self.handle = _rclpy.Subscription(node.handle, msg_type, self.topic,
                                              qos.get_c_qos_profile())

    def take(self, limit: int) -> List[bytes]:
        """Up to `limit` messages already received, oldest first (never waits)."""
        out = []
        with self.handle:
            while len(out) < limit:
                got = self.handle.take_message(self.msg_type, True)
                if got is None:
                    break
                out.append(got[0])
        return out

    def publisher_count(self) -> int:
        return self.handle.get_publisher_count()

    def destroy(self):
        if self.handle is not None:
            self.handle.destroy_when_not_in_use()
            self.handle = None
