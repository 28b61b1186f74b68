"""Player node: record a run, play it back, record the playback, compare the two streams
(decoded values and log times; not bytes: Fast CDR leaves padding uninitialised); and
timed playback with a rate factor and the player's own /clock."""

import numpy as np
import pytest
from scipy.stats import theilslopes

import record_harness as H

from tslip_vp.bag import open_bag  # noqa: E402
from tslip_vp.ros.engine_bag import engine_messages  # noqa: E402

NS = H.unique_ns("play")
NS_PER_S = 1_000_000_000


@pytest.fixture(scope="module")
def original(tmp_path_factory):
    """A run recorded over DDS: test publishers -> recorder."""
    tmp = tmp_path_factory.mktemp("play")
    bag = tmp / "original"
    messages = list(engine_messages(H.short_scenario(n_steps=4, kind="step_down", i_sd=2)))
    with H.recorder(tmp, bag, NS, name="rec_original") as rec:
        with H.Publishers(NS) as pubs:
            pubs.wait_matched(1)
            pubs.publish_run(messages)
            pubs.wait_acked()
        assert rec.wait(30) == 0, rec.output()
    return tmp, bag


def stream(bag):
    got, _ = H.read_rosbags(bag)
    return {topic: [(t, H.values(m)) for t, m in rows] for topic, rows in got.items()}


def test_fast_playback_recorded_again_equals_the_original(original):
    tmp, bag = original
    again = tmp / "replayed"
    with H.recorder(tmp, again, NS, name="rec_replay") as rec:
        with H.player(tmp, bag, fast=True, wait_for_subscribers=1) as play:
            assert play.wait(60) == 0, play.output()
        assert rec.wait(30) == 0, rec.output()      # final status seen, the player has left
    out = play.output()
    n = open_bag(bag).message_count
    assert f"published {n} messages" in out and "not every subscriber" not in out
    a, b = stream(bag), stream(again)
    assert a.keys() == b.keys() and len(a) >= 8
    for topic in a:
        assert len(b[topic]) == len(a[topic]), topic
        assert b[topic] == a[topic], topic           # same values, same log times
    qa, qb = open_bag(bag).topics, open_bag(again).topics
    assert qb[f"{NS}/episode_status"].qos[0]["durability"] == "transient_local"
    assert {q["reliability"] for t in qb.values() for q in t.qos} == {"reliable"}
    assert qa[f"{NS}/state"].type_hash == qb[f"{NS}/state"].type_hash


def test_timed_playback_keeps_the_timing_at_a_rate_and_publishes_clock(original):
    tmp, bag = original
    src = open_bag(bag)
    rate = 2.0
    again = tmp / "timed"
    with H.recorder(tmp, again, NS, name="rec_timed") as rec:
        with H.player(tmp, bag, rate=rate, publish_clock=True, clock_topic=f"{NS}/clock",
                      wait_for_subscribers=1, topics=[f"{NS}/state", f"{NS}/contact",
                                                      f"{NS}/episode_status"]) as play:
            assert play.wait(60) == 0, play.output()
        assert rec.wait(30) == 0, rec.output()
    got = open_bag(again)
    assert set(got.topics) == {f"{NS}/state", f"{NS}/contact", f"{NS}/episode_status",
                               f"{NS}/clock"}
    assert got.topics[f"{NS}/state"].count == src.topics[f"{NS}/state"].count
    # every message's publish time (the DDS send time, wall clock) against its log time:
    # a line of slope 1/rate, the messages close to it. The fit is Theil-Sen's (the median
    # of the pairwise slopes): a stall of the loaded machine delays a stretch that the player
    # then catches up, which tilts a least-squares line (seen: slope 0.464 for 0.5)
    recs = list(got.records(list(got.topics)))
    log = np.array([r[2] for r in recs], dtype=float) / NS_PER_S
    pub = np.array([r[4] for r in recs], dtype=float) / NS_PER_S
    log, pub = log - log.min(), pub - pub.min()
    assert len(recs) > 500 and log.max() > 0.5
    every = np.linspace(0, len(log) - 1, 400).astype(int)      # 80k pairs, not 6M
    slope = theilslopes(pub[every], log[every])[0]
    assert abs(slope * rate - 1.0) <= 0.05, slope
    # the line's offset: the median residual. (theilslopes' own intercept, median(pub) -
    # slope median(log), puts the line through the middle message: when that one lies in a
    # delayed stretch, every on-time message reads as late by the stretch's delay; seen:
    # median 0.104 s, all topics alike)
    offset = np.median(pub - slope * log)
    late = np.abs(pub - (offset + slope * log))
    # typical jitter small; a stall of the loaded machine may delay a stretch, not the run
    assert np.median(late) < 0.025 and late.max() < 0.5, (np.median(late), late.max())
    # the player's clock: one tick per distinct log time of what it played, increasing
    played = sorted({t for _, _, t, _ in src.messages([f"{NS}/state", f"{NS}/contact",
                                                        f"{NS}/episode_status"])})
    clocks = [t for _, _, t, _ in got.messages([f"{NS}/clock"])]
    assert clocks == played
