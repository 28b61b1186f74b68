"""A missing, empty, truncated or foreign bag gets one clear sentence and a non-zero
exit status from the CLI (bag info, bag repair, report), never a traceback; so does a
recorder asked to overwrite an existing bag."""
import subprocess
import sys

import pytest

import record_harness as H

from tslip_vp.cli import main  # noqa: E402
from tslip_vp.ros.engine_bag import record_engine  # noqa: E402


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("errors")
    record_engine(H.short_scenario(n_steps=7), tmp / "good")     # ~2.5 s: three chunks
    data = (tmp / "good" / "good_0.mcap").read_bytes()
    (tmp / "empty.mcap").write_bytes(b"")
    (tmp / "text.mcap").write_text("this is not a bag\n")
    (tmp / "header_only.mcap").write_bytes(data[:20])
    (tmp / "cut").mkdir()
    (tmp / "cut" / "cut_0.mcap").write_bytes(data[:len(data) * 3 // 4])
    (tmp / "nobag").mkdir()
    return tmp


CASES = {
    "missing": ("missing", "does not exist"),
    "empty": ("empty.mcap", "is empty"),
    "not MCAP": ("text.mcap", "is not an MCAP file"),
    "cut in the header": ("header_only.mcap", "nothing can be recovered"),
    "folder without a bag": ("nobag", "holds no .mcap file"),
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("command", [["bag", "info"], ["report"], ["bag", "repair"]],
                         ids=["info", "report", "repair"])
def test_bad_bags_give_one_sentence_and_status_2(bags, case, command, capsys, tmp_path):
    name, words = CASES[case]
    extra = [str(tmp_path / "out")]
    rc = main(command + [str(bags / name)] + (extra if command[-1] == "repair" else
                                               ["--out", extra[0]] if command == ["report"]
                                               else []))
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith("tslip-vp: ") and words in err and err.count("\n") == 1, err


def test_a_cut_bag_is_reported_with_what_was_recovered(bags, capsys, tmp_path):
    assert main(["bag", "info", str(bags / "cut")]) == 0
    out = capsys.readouterr().out
    assert "RECOVERED" in out and "not closed properly" in out
    assert main(["report", str(bags / "cut"), "--out", str(tmp_path / "rep")]) == 0
    out = capsys.readouterr().out
    assert "note:" in out and "recovered" in out and "steps.csv" in out


def test_a_foreign_bag_is_refused_by_report(tmp_path, capsys):
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String
    from tslip_vp.bag import BagWriter, default_qos
    with BagWriter(tmp_path / "chat", {}) as w:
        w.add_topic("/chat", "std_msgs/msg/String", default_qos())
        w.write("/chat", serialize_message(String(data="hi")), 1)
    assert main(["report", str(tmp_path / "chat")]) == 2
    assert "not a recording of a tslip_vp simulation" in capsys.readouterr().err


def test_the_cli_itself_prints_no_traceback(bags):
    p = subprocess.run([sys.executable, "-m", "tslip_vp.cli", "report", str(bags / "text.mcap")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().count("\n") == 0 and "is not an MCAP file" in p.stderr


def test_the_recorder_refuses_to_overwrite_a_bag(bags, tmp_path):
    with H.recorder(tmp_path, bags / "good", H.unique_ns("rec_err")) as rec:
        assert rec.wait(30) == 2
    err = rec.err_path.read_text()
    assert "already exists" in err and "Traceback" not in err
