"""Player node options: `remap` moves the played topics (recorded again under the new
prefix, equal to the original), `wait_timeout` ends a wait for subscribers that never come
(exit 2, the topics named), and a bad bag or rule is one line and exit 2, no traceback."""

import pytest

import record_harness as H

from tslip_vp.ros.engine_bag import record_engine  # noqa: E402

NS = H.unique_ns("play_opt")
NS2 = H.unique_ns("replay_opt")


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """A short run written as the node suite records it (in-process, real messages)."""
    tmp = tmp_path_factory.mktemp("play_opt")
    record_engine(H.short_scenario(n_steps=3), tmp / "run", namespace=NS)
    return tmp / "run"


def test_remap_moves_the_topics_and_the_replay_equals_the_original(bag, tmp_path):
    again = tmp_path / "remapped"
    with H.recorder(tmp_path, again, NS2) as rec:
        with H.player(tmp_path, bag, fast=True, wait_for_subscribers=1,
                      remap=[f'"{NS}:{NS2}"']) as play:   # quoted: YAML
            assert play.wait(60) == 0, play.output()
        assert rec.wait(30) == 0, rec.output()
    a, _ = H.read_rosbags(bag)
    b, _ = H.read_rosbags(again)
    # the bag's own /clock is not under the prefix: it is played unmoved, and not recorded
    moved = {t: rows for t, rows in a.items() if t.startswith(NS + "/")}
    assert len(moved) >= 6
    assert set(b) == {NS2 + t[len(NS):] for t in moved}
    for t, rows in moved.items():
        assert [(s, H.values(m)) for s, m in b[NS2 + t[len(NS):]]] == [
            (s, H.values(m)) for s, m in rows], t


def test_wait_timeout_ends_a_wait_for_subscribers_that_never_come(bag, tmp_path):
    # nobody subscribes the played topics (a namespace no one else uses)
    with H.player(tmp_path, bag, wait_for_subscribers=1, wait_timeout=1.0,
                  topics=[f"{NS}/state", f"{NS}/contact"]) as play:
        assert play.wait(60) == 2, play.output()
    err = play.err_path.read_text()
    # one line naming the wait, the timeout and the topics (whatever its wording)
    assert err.startswith("player: ") and len(err.strip().splitlines()) == 1, err
    assert "after 1 s" in err and "no matched subscriber" in err, err
    assert f"{NS}/state" in err and f"{NS}/contact" in err and "Traceback" not in err
    assert "published" not in play.out_path.read_text()          # nothing was played


@pytest.mark.parametrize("what", ["missing", "not a bag", "no bag", "bad remap"])
def test_bad_input_is_one_line_and_exit_2(bag, tmp_path, what):
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "notes.txt").write_text("not a bag\n")
    params, words = {
        "missing": ({"bag": str(tmp_path / "nowhere")}, [str(tmp_path / "nowhere")]),
        "not a bag": ({"bag": str(tmp_path / "junk")}, [str(tmp_path / "junk")]),
        "no bag": ({}, ["no bag given"]),
        "bad remap": ({"bag": str(bag), "remap": ["/sim1"]}, ["'/sim1'", "from_prefix:to_prefix"]),
    }[what]
    with H.NodeProc("tslip_vp.ros.player_node", tmp_path, "player", "", params) as play:
        assert play.wait(60) == 2, play.output()
    err = play.err_path.read_text()
    assert err.startswith("player: ") and err.count("\n") == 1, err
    assert all(w in err for w in words) and "Traceback" not in err, err
