"""An outside peer on a simulation's topics, run as its own process by the identity tests.

    python test/dds_peer.py MODE --namespace /ns [options]

Modes (each prints "ready" on stdout once its endpoints match the plant's, then works until
it is killed, or for --duration seconds):

  flood     publish hip torque commands at --rate per second. --kind valid: finite torques
            for ticks just ahead of the plant's latest state, carrying --run-id and
            --controller-id (a second controller answering a run not its own); --kind nan:
            NaN torques for the plant's latest tick with no identity (run_id 0), as a
            `ros2 topic pub` would send; --kind far: valid torques for far-future ticks.
  stranger  once the plant is at tick 50: publish a valid hip torque for a future tick
            (--tick) with --run-id and --controller-id, and one for the tick after with no
            identity, then stay.
  viewer    subscribe to state, contact and clock (RELIABLE, KEEP_ALL) and spin.
  stuck     subscribe to state, contact and clock (RELIABLE, KEEP_ALL) and never spin.
  churn     content-filtered readers (the filter set at creation, as rclcpp's
            ContentFilterOptions do) of state, contact, step_summary, episode_status,
            hip_torque and touchdown: one of each stays, a second one of each is created and
            destroyed again and again (--duration), as a user's filtered viewers that come
            and go would. Fast DDS 2.14 changes a writer's table of its readers' filters on
            such a discovery without a lock while the writer publishes (eProsima/Fast-DDS
            #4878). Says "churned N" on stderr after the first round and every 600, on stdout
            at the end.

It uses plain rclpy with Fast DDS's defaults (not the suite's DDS profile), as a user's
tool would: a killed one stays in the graph for Fast DDS's default 20 s lease.
"""
from __future__ import annotations

import argparse
import faulthandler
import math
import os
import signal
import sys
import time


def main() -> int:
    faulthandler.enable()            # a crash says where (the harness prints this stderr)
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["flood", "stranger", "viewer", "stuck", "churn"])
    ap.add_argument("--namespace", default="")
    ap.add_argument("--rate", type=float, default=10000.0)
    ap.add_argument("--kind", choices=["valid", "nan", "far"], default="valid")
    ap.add_argument("--run-id", type=int, default=0)
    ap.add_argument("--controller-id", type=int, default=0)
    ap.add_argument("--tick", type=int, default=0)
    ap.add_argument("--torque", type=float, default=5.0)
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--readers", type=int, default=1,
                    help="hip_torque readers to be matched with before publishing (the "
                         "plant has one; a second, for the strangers' commands, once they "
                         "flood)")
    a = ap.parse_args()

    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from tslip_vp_msgs.msg import ContactEvent, HipTorqueCommand, State

    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    rclpy.init()
    node = rclpy.create_node("dds_peer", namespace=a.namespace or None)
    keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    end = time.monotonic() + a.duration

    def wait(pred, what):
        deadline = time.monotonic() + 60
        while not pred():
            if time.monotonic() > deadline:
                print(f"dds_peer: no {what} in 60 s", file=sys.stderr, flush=True)
                sys.exit(3)
            rclpy.spin_once(node, timeout_sec=0.02)

    if a.mode in ("viewer", "stuck"):
        subs = [node.create_subscription(t, n, lambda m: None, keep_all)
                for t, n in ((State, "state"), (ContactEvent, "contact"), (Clock, "clock"))]
        wait(lambda: all(s.get_publisher_count() > 0 for s in subs), "plant")
        print("ready", flush=True)
        if a.mode == "stuck":
            while time.monotonic() < end:
                time.sleep(0.5)              # its readers fill and never acknowledge more
        else:
            while time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.1)
        return 0

    if a.mode == "churn":
        from tslip_vp.ros.filters import RUN, U64_MAX, subscribe_filtered
        from tslip_vp_msgs.msg import EpisodeStatus, StepSummary, TouchdownCommand
        types = ((State, "state"), (ContactEvent, "contact"), (StepSummary, "step_summary"),
                 (EpisodeStatus, "episode_status"), (HipTorqueCommand, "hip_torque"),
                 (TouchdownCommand, "touchdown"))

        def filtered(t, name):
            sub, ok = subscribe_filtered(
                node, lambda t_, n_, q_: node.create_subscription(t_, n_, lambda m: None, q_),
                t, name, keep_all, RUN, [1, U64_MAX])
            assert ok, "no content filtering in this RMW"
            return sub
        stay = [filtered(t, n) for t, n in types]
        wait(lambda: all(s.get_publisher_count() > 0 for s in stay), "plant and controller")
        print("ready", flush=True)
        n = 0
        while time.monotonic() < end:
            for t, name in types:
                node.destroy_subscription(filtered(t, name))
                n += 1
                if n == len(types) or n % 600 == 0:
                    sys.stderr.write(f"dds_peer: churned {n}\n")
            rclpy.spin_once(node, timeout_sec=0.0)
        print(f"churned {n}", flush=True)
        return 0

    pub = node.create_publisher(HipTorqueCommand, "hip_torque", keep_all)
    latest = [0]
    best_effort = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                             reliability=ReliabilityPolicy.BEST_EFFORT)
    sub = node.create_subscription(State, "state", lambda m: latest.__setitem__(0, m.tick),
                                   best_effort)
    wait(lambda: pub.get_subscription_count() >= a.readers and sub.get_publisher_count() > 0,
         "plant")
    msg = HipTorqueCommand()
    msg.run_id, msg.controller_id = a.run_id, a.controller_id
    print("ready", flush=True)
    if a.mode == "stranger":
        wait(lambda: latest[0] >= 50, "state of tick 50")     # the plant runs, bound
        msg.tick, msg.torque = a.tick, a.torque
        pub.publish(msg)
        anonymous = HipTorqueCommand(tick=a.tick + 1, torque=-a.torque)   # no identity at all
        pub.publish(anonymous)
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.1)
        return 0

    # flood: batches of 1 ms worth of messages, paced by the wall clock, never above --rate:
    # what a stall kept from being sent (a full KEEP_ALL writer blocks publish() 100 ms, as
    # while the plant warms up) is dropped, not sent later in a burst (that made the plant
    # count 17-19k strangers per second of its run for a 10k/s flood)
    t0, n, sent = time.monotonic(), 0, 0
    far = 10 ** 9
    batch = max(1, int(a.rate / 1000))
    while time.monotonic() < end:
        due = int((time.monotonic() - t0) * a.rate)
        n = max(n, due - batch)
        while n < due:
            if a.kind == "nan":
                msg.tick, msg.torque = latest[0], math.nan
            elif a.kind == "far":
                far += 1
                msg.tick, msg.torque = far, a.torque
            else:
                msg.tick, msg.torque = latest[0] + 1 + n % 5, a.torque
            try:
                pub.publish(msg)
                sent += 1
            except Exception:
                pass
            n += 1
        rclpy.spin_once(node, timeout_sec=0.0005)
        if n % 20000 < batch:
            sys.stderr.write(f"dds_peer: {sent} sent, {n - sent} not\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
