"""parallel.Background, the figures' helper processes of `reproduce`: init runs once (the
second helper is forked from the first, with what init loaded), jobs spread over both,
results in the order of each one's jobs, an error of a job or of init raised by result()."""
import math
import os

import pytest

from tslip_vp.gait.parallel import Background

LOADED = {}


def _init():
    LOADED["by"] = os.getpid()


def _who(x):
    return os.getpid(), LOADED.get("by"), x


def _fail():
    raise ImportError("no such module here")


def test_init_once_jobs_on_both_helpers_in_order():
    with Background(_init, processes=2) as bg:
        got = [f.result() for f in [bg.submit(_who, k) for k in range(6)]]
    pids = {pid for pid, _, _ in got}
    assert len(pids) == 2 and os.getpid() not in pids
    assert len({by for _, by, _ in got}) == 1 and got[0][1] in pids     # one init, inherited
    assert [x for _, _, x in got] == list(range(6))


def test_errors_are_raised_by_result():
    with Background(None, processes=2) as bg:
        bad = bg.submit(math.sqrt, -1.0)
        good = bg.submit(math.sqrt, 9.0)
        assert good.result() == 3.0
        with pytest.raises(ValueError):
            bad.result()
    with Background(_fail) as bg:
        with pytest.raises(ImportError, match="no such module"):
            bg.submit(math.sqrt, 1.0).result()
