"""kill -9 of the recorder mid-run: at most the last flush interval (0.5 s of simulation)
is lost; the product's reader recovers the rest and says so; `tslip-vp bag repair`
rewrites it into a complete bag that rosbags reads and deserializes completely."""
import signal
import subprocess
import sys

import pytest

import record_harness as H

from rosbags.rosbag2 import Reader, ReaderError  # noqa: E402

from tslip_vp.bag import open_bag  # noqa: E402
from tslip_vp.ros.engine_bag import engine_messages  # noqa: E402

NS = H.unique_ns("rec_kill")
FLUSH_S = 0.5
NS_PER_S = 1_000_000_000


def cli(*args):
    return subprocess.run([sys.executable, "-m", "tslip_vp.cli", *args], capture_output=True,
                          text=True, timeout=120, env=H.dds_env())


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """Publish ~2.5 s of a run in slices, each acknowledged (so in the recorder's reader);
    once the recorder has flushed up to the last slice minus the interval, SIGKILL it."""
    tmp = tmp_path_factory.mktemp("kill")
    bag = tmp / "run"
    messages = [m for m in engine_messages(H.short_scenario(n_steps=8))
                if m[2] <= 2.5 * NS_PER_S]
    with H.recorder(tmp, bag, NS, flush_interval=FLUSH_S, wall_flush_interval=0.0) as rec:
        with H.Publishers(NS) as pubs:
            pubs.wait_matched(1)
            sl = 0.25 * NS_PER_S
            for k in range(int(2.5 * NS_PER_S // sl) + 1):
                pubs.publish_run([m for m in messages if k * sl <= m[2] < (k + 1) * sl])
                pubs.wait_acked()
            last = max(H.stamp_ns(m) for ms in pubs.published.values() for m in ms)

            def flushed():
                try:
                    b = open_bag(bag)      # reads the live file as the recorder leaves it
                except Exception:
                    return False
                return b.end_ns is not None and b.end_ns >= last - FLUSH_S * NS_PER_S
            H.wait_until(flushed, 30, "the recorder's flushes")
            assert rec.popen.poll() is None, rec.output()
            rec.signal(signal.SIGKILL)
            assert rec.wait(10) == -signal.SIGKILL
    return bag, pubs.published, last


def test_reader_recovers_all_but_the_last_flush_interval(killed):
    bag, published, last = killed
    b = open_bag(bag)
    print(b.report)
    assert b.recovered and "not closed properly" in b.report
    assert f"recovered {b.message_count} messages" in b.report
    assert b.end_ns >= last - FLUSH_S * NS_PER_S
    assert b.provenance["version"] and b.provenance["recorder"]["flush_interval"] == FLUSH_S
    with pytest.raises(ReaderError):           # the independent reader refuses the cut file
        with Reader(bag) as r:
            list(r.messages())


def test_repair_gives_a_complete_bag_with_a_prefix_of_every_topic(killed, tmp_path):
    bag, published, last = killed
    recovered = open_bag(bag)
    info = cli("bag", "info", str(bag))
    assert info.returncode == 0, info.stderr
    assert "RECOVERED" in info.stdout and f"recovered {recovered.message_count} messages" in info.stdout
    fixed = tmp_path / "fixed"
    rep = cli("bag", "repair", str(bag), str(fixed))
    assert rep.returncode == 0, rep.stderr
    assert f"Wrote a complete bag with {recovered.message_count} messages" in rep.stdout
    got, _ = H.read_rosbags(fixed)             # rosbags: complete, every message deserialized
    assert sum(len(v) for v in got.values()) == recovered.message_count
    for name, msgs in published.items():
        rows = got.get(f"{NS}/{name}", [])
        # what was lost is the tail; the rest is exactly what was published, in order
        assert [H.values(m) for _, m in rows] == [H.values(H.wire(m)) for m in msgs[:len(rows)]]
        lost = [H.stamp_ns(m) for m in msgs[len(rows):]]
        assert not lost or min(lost) >= last - FLUSH_S * NS_PER_S - 1_000_000, name
    assert len(got[f"{NS}/state"]) >= 1900
    again = open_bag(fixed)
    assert not again.recovered and again.provenance == recovered.provenance
