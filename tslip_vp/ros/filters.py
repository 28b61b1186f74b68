"""Content-filtered subscriptions and subscriptions no executor sees (run identity, floods).

A flood of commands that the plant's Python has to take one by one delays the bound
controller's commands behind it (one reader queue, first in first out): at a few thousand
messages per second a lockstep run stalls. So the plant filters by identity inside DDS:
its command subscriptions are content-filtered topics (DDS-SQL, evaluated by Fast DDS on
the writer's side or in its receive thread, never in Python) that pass only its run's
commands; other runs' and identity-less commands reach it through a second, inverse filter
on a subscription that no executor waits on, which the plant drains at a bounded rate to
count and refuse them (CONTRACT.md, "Run identity").

Jazzy's rclpy has no content-filter API (it came in later distributions); rcl has, and this
calls it through ctypes on the rcl_subscription_t that an rclpy subscription wraps. Where
the RMW has no content filtering (e.g. Cyclone DDS) the subscription is an ordinary one
(`subscribe_filtered` says so, `set_filter` returns False) and the nodes' own identity
checks (two integer compares per message) are all there is.

A filter is set when the DDS reader is created (`subscribe_filtered`), never first on a
reader that exists: rmw_fastrtps makes a reader's first filter by destroying its DataReader
and creating another one (a new GUID). A writer in another process that matched the first
reader and published at once sent to it only, and on a volatile topic the new reader never
gets those samples (seen: a plant that counted a controller's first state reader as its
subscriber published State 0 into it; 8 of 15 cross-process trials lost the first samples).
Later `set_filter` calls only change the expression's parameters: the reader stays.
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


class _Time(ctypes.Structure):                   # rmw_time_t
    _fields_ = [("sec", ctypes.c_uint64), ("nsec", ctypes.c_uint64)]


class _QoS(ctypes.Structure):                    # rmw_qos_profile_t
    _fields_ = [("history", ctypes.c_int), ("depth", ctypes.c_size_t),
                ("reliability", ctypes.c_int), ("durability", ctypes.c_int),
                ("deadline", _Time), ("lifespan", _Time), ("liveliness", ctypes.c_int),
                ("liveliness_lease_duration", _Time),
                ("avoid_ros_namespace_conventions", ctypes.c_bool)]


class _RmwSubOptions(ctypes.Structure):          # rmw_subscription_options_t
    _fields_ = [("rmw_specific_subscription_payload", ctypes.c_void_p),
                ("ignore_local_publications", ctypes.c_bool),
                ("require_unique_network_flow_endpoints", ctypes.c_int),
                ("content_filter_options", ctypes.c_void_p)]


class _SubOptions(ctypes.Structure):             # rcl_subscription_options_t
    _fields_ = [("qos", _QoS), ("allocator", _Allocator),
                ("rmw_subscription_options", _RmwSubOptions),
                ("disable_loaned_message", ctypes.c_bool)]


class _Subscription(ctypes.Structure):           # rcl_subscription_t: its implementation
    _fields_ = [("impl", ctypes.c_void_p)]


# Jazzy's sizes (rcl 9.2, rmw 7.3; checked with the installed headers)
assert ctypes.sizeof(_QoS) == 88 and ctypes.sizeof(_SubOptions) == 160


class _ErrorString(ctypes.Structure):            # rcutils_error_string_t
    _fields_ = [("str", ctypes.c_char * 1024)]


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
            lib.rcl_subscription_get_options.restype = ctypes.POINTER(_SubOptions)
            lib.rcl_subscription_get_options.argtypes = [ctypes.c_void_p]
            lib.rcl_subscription_options_set_content_filter_options.argtypes = [
                ctypes.c_char_p, ctypes.c_size_t, ctypes.POINTER(ctypes.c_char_p),
                ctypes.POINTER(_SubOptions)]
            lib.rcl_subscription_options_fini.argtypes = [ctypes.POINTER(_SubOptions)]
            lib.rcl_subscription_init.argtypes = [
                ctypes.POINTER(_Subscription), ctypes.c_void_p, ctypes.c_void_p,
                ctypes.c_char_p, ctypes.POINTER(_SubOptions)]
            lib.rcl_subscription_fini.argtypes = [ctypes.POINTER(_Subscription), ctypes.c_void_p]
            lib.rcl_subscription_get_content_filter.argtypes = [
                ctypes.c_void_p, ctypes.POINTER(_FilterOptions)]
            lib.rcl_subscription_is_cft_enabled.restype = ctypes.c_bool
            lib.rcl_subscription_is_cft_enabled.argtypes = [ctypes.c_void_p]
            lib.reset_error = ctypes.CDLL("librcutils.so").rcutils_reset_error
            lib.error_string = ctypes.CDLL("librcutils.so").rcutils_get_error_string
            lib.error_string.restype = _ErrorString
            _RCL = lib
        except (OSError, AttributeError):
            _RCL = False
    return _RCL


def set_filter(handle, expression: str, parameters: Sequence[object]) -> bool:
    """Change the content filter of a subscription made with one (subscribe_filtered):
    it then passes only the samples for which the DDS-SQL `expression` holds (%0, %1, ...
    are `parameters`). On a subscription without a filter this replaces its DDS reader
    (module docstring): do not. Fast DDS 2.14 evaluates filters without a lock against
    such a change: a writer (or the reader) evaluating it while samples flow may crash, so
    change one only while nothing is being published to it.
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


def get_filter(handle):
    """(expression, [parameters]) of a subscription's content filter in effect, or None.
    handle: an rclpy Subscription's handle, or a raw rclpy subscription object."""
    lib = _rcl()
    if not lib:
        return None
    with handle:
        ptr = ctypes.c_void_p(handle.pointer)
        if not lib.rcl_subscription_is_cft_enabled(ptr):
            return None
        opts = lib.rcl_get_zero_initialized_subscription_content_filter_options()
        if lib.rcl_subscription_get_content_filter(ptr, ctypes.byref(opts)) != 0:
            lib.reset_error()
            return None
        a = opts.expression_parameters
        out = (opts.filter_expression.decode(), [a.data[i].decode() for i in range(a.size)])
        lib.rcl_subscription_content_filter_options_fini(ptr, ctypes.byref(opts))
    return out


def _placeholder(msg_type) -> str:
    # a hidden topic (its name begins with an underscore) that nothing publishes on
    return f"_tslip_vp_unfiltered_{msg_type.__name__.lower()}"


def _type_support(msg_type) -> int:
    from rclpy.type_support import check_for_type_support
    check_for_type_support(msg_type)
    get = ctypes.pythonapi.PyCapsule_GetPointer
    get.restype, get.argtypes = ctypes.c_void_p, [ctypes.py_object, ctypes.c_char_p]
    return get(msg_type.__class__._TYPE_SUPPORT, None)


def _rcl_error(lib, what: str) -> RuntimeError:
    text = lib.error_string().str.decode(errors="replace")
    lib.reset_error()
    return RuntimeError(f"{what}: {text}")


def _move_to_topic(node, handle, msg_type, topic: str, expression: str,
                   parameters: Sequence[object]) -> bool:
    """Give the rclpy subscription `handle` (made on the placeholder topic) a DDS reader on
    `topic` created with its content filter set, and destroy the placeholder's. rcl makes
    the reader (rcl_subscription_init, the filter in its options, as rclcpp does); the rcl
    subscription the rclpy object wraps then takes over its implementation (an
    rcl_subscription_t is one pointer to it). Returns whether the filter is in effect (False:
    an RMW without content filtering; the reader on `topic` passes everything)."""
    lib = _rcl()
    with node.handle, handle:
        node_ptr, sub_ptr = node.handle.pointer, handle.pointer
        placeholder = ctypes.cast(sub_ptr, ctypes.POINTER(_Subscription)).contents
        # the QoS and allocator rclpy gave the placeholder (no filter yet: rclpy sets none)
        opts = _SubOptions.from_buffer_copy(lib.rcl_subscription_get_options(sub_ptr).contents)
        if opts.rmw_subscription_options.content_filter_options:
            raise RuntimeError("the subscription has a content filter already")
        args = (ctypes.c_char_p * max(1, len(parameters)))(*[str(p).encode()
                                                             for p in parameters])
        filtered = lib.rcl_subscription_options_set_content_filter_options(
            expression.encode(), len(parameters), args, ctypes.byref(opts)) == 0
        if not filtered:
            lib.reset_error()
        new = _Subscription()
        ret = lib.rcl_subscription_init(ctypes.byref(new), node_ptr, _type_support(msg_type),
                                        topic.encode(), ctypes.byref(opts))
        if ret != 0 and filtered:
            # the RMW refused the filter: an ordinary reader then (the checks remain)
            lib.reset_error()
            lib.rcl_subscription_options_fini(ctypes.byref(opts))
            filtered = False
            ret = lib.rcl_subscription_init(ctypes.byref(new), node_ptr,
                                            _type_support(msg_type), topic.encode(),
                                            ctypes.byref(opts))
        if ret != 0:
            lib.rcl_subscription_options_fini(ctypes.byref(opts))
            raise _rcl_error(lib, f"cannot subscribe to {topic!r}")
        # (the new implementation owns the filter options now: rcl_subscription_fini frees them)
        placeholder.impl, new.impl = new.impl, placeholder.impl
        if lib.rcl_subscription_fini(ctypes.byref(new), node_ptr) != 0:
            lib.reset_error()
        return filtered and bool(lib.rcl_subscription_is_cft_enabled(sub_ptr))


def subscribe_filtered(node, subscribe, msg_type, topic: str, qos, expression: str,
                       parameters: Sequence[object], **kwargs):
    """(subscription, filtered): subscribe(msg_type, name, qos, **kwargs), an rclpy
    subscription (Node.create_subscription, TakeLoop.subscribe), on `topic`, whose DDS reader
    passes only the samples for which the DDS-SQL `expression` holds (%0, %1, ... are
    `parameters`) from its creation on: no writer ever matches a reader of it that is later
    replaced (module docstring). It is made on a hidden placeholder topic first and moved
    (_move_to_topic); its QoS events (incompatible QoS, incompatible type: rclpy's default
    warnings) are made again on the reader it ends with. filtered is False where the RMW has
    no content filtering: an ordinary subscription on `topic` then."""
    if not _rcl():
        return subscribe(msg_type, topic, qos, **kwargs), False
    from rclpy.event_handler import SubscriptionEventCallbacks
    sub = subscribe(msg_type, _placeholder(msg_type), qos, **kwargs)
    try:
        # the placeholder reader's events go with it (they point at its RMW subscription)
        for ev in sub.event_handlers:
            node.remove_waitable(ev)
            ev.destroy()
        sub.event_handlers = []
        filtered = _move_to_topic(node, sub.handle, msg_type, topic, expression, parameters)
    except Exception:
        node.destroy_subscription(sub)
        raise
    sub.topic = topic
    sub.event_handlers = SubscriptionEventCallbacks().create_event_handlers(
        sub.callback_group, sub.handle, sub.topic_name)
    for ev in sub.event_handlers:
        node.add_waitable(ev)
    return sub, filtered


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

    def __init__(self, node, msg_type, topic: str, qos, expression: str = "",
                 parameters: Sequence[object] = ()):
        """With an `expression`, its reader is created with that content filter (see
        subscribe_filtered; self.filtered says whether it is in effect)."""
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        self.msg_type = msg_type
        self.topic = node.resolve_topic_name(topic)
        self.filtered = False
        first = _placeholder(msg_type) if expression and _rcl() else self.topic
        with node.handle:
            self.handle = _rclpy.Subscription(node.handle, msg_type, first,
                                              qos.get_c_qos_profile())
        if first != self.topic:
            try:
                self.filtered = _move_to_topic(node, self.handle, msg_type, self.topic,
                                               expression, parameters)
            except Exception:
                self.destroy()
                raise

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
