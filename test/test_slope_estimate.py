"""The controller's slope estimate (CONVENTIONS.md, "Leg damping"): 'consecutive' tells a
slope from a single drop, so the damping and touch-down angle a slope needs are not given
to a drop, and the step offsets (a drop's own damping among them) answer only the change
the slope does not explain."""
import dataclasses

import pytest

from tslip_vp.core.apex import ApexInfo, ApexLaws
from tslip_vp.core.params import ControllerParams, ParameterError, offset_value

C0 = 700.0
DAMP = (9000.0, -3000.0, 0.0)
TD_SLOPE = (0.08, -0.02, 0.0)
TD_STEP = (-0.01, 0.004, 0.0)
DROP_DAMP = (4000.0, -1500.0, 300.0)


def _apex(i, ground=0.0):
    return ApexInfo(i, 1.05 + ground, 5.0, 1.43, 0.42, ground, 1.43, 1.43, 0.42)


def _laws(estimate, n=3):
    # every eq. 3 / 4 gain zero: the commands are the offsets and slope laws alone
    cp = ControllerParams(theta_td=1.17, r_vp=-0.3, xdot_des=5.0, theta_des=1.43,
                          leg_damping_offset=DAMP, theta_td_slope_offset=TD_SLOPE,
                          theta_td_offset=TD_STEP, slope_window=n, slope_estimate=estimate)
    return ApexLaws(cp, _apex(0), C0)


def _run(laws, ground):
    return [laws.on_apex(_apex(i, g)) for i, g in enumerate(ground[1:], start=1)]


def test_a_single_drop_gets_the_step_offsets_and_no_slope_law():
    ground = [0.0, 0.0, -0.3, -0.3, -0.3, -0.3, -0.3]
    got = _run(_laws("consecutive"), ground)
    assert [c.leg_damping for c in got] == [C0] * 6
    assert got[1].theta_td == pytest.approx(1.17 + offset_value(TD_STEP, -0.3), abs=1e-15)
    assert [c.theta_td for c in got[2:]] == [1.17] * 4
    # 'mean' gives the same drop the damping of a slope of 10 cm per step for 3 steps
    mean = _run(_laws("mean"), ground)
    assert [c.leg_damping for c in mean[1:4]] == pytest.approx(
        [C0 + offset_value(DAMP, -0.1)] * 3, rel=1e-12)


def test_a_slope_ramps_the_damping_and_angle_from_its_second_apex():
    n, dy = 3, -0.2
    ground = [0.0] + [dy * i for i in range(1, 10)]
    got = _run(_laws("consecutive", n), ground)
    s = [0.0] + [dy * min(k, n) / n for k in range(1, 9)]     # slope estimate at apex 1..9
    assert [c.leg_damping for c in got] == pytest.approx(
        [C0 + offset_value(DAMP, v) for v in s], rel=1e-12)
    # the first apex is a drop like any other (step offset); from the second the slope
    # explains the change: no step offset, the slope's angle
    want = [1.17 + offset_value(TD_STEP, dy)] + [1.17 + offset_value(TD_SLOPE, v) for v in s[1:]]
    assert [c.theta_td for c in got] == pytest.approx(want, abs=1e-15)


def test_a_slope_that_changes_keeps_only_the_repeated_part():
    # 10 cm then 30 cm per step: 10 cm of the second change is the slope's, 20 cm a drop
    laws = _laws("consecutive", 1)
    got = _run(laws, [0.0, -0.1, -0.4])
    assert got[1].leg_damping == pytest.approx(C0 + offset_value(DAMP, -0.1), rel=1e-12)
    assert got[1].theta_td == pytest.approx(
        1.17 + offset_value(TD_STEP, -0.2) + offset_value(TD_SLOPE, -0.1), abs=1e-15)


def test_a_drop_gets_its_own_damping_on_its_step_only():
    def laws(n=3):
        cp = dataclasses.replace(_laws("consecutive", n).cp, leg_damping_drop_offset=DROP_DAMP)
        return ApexLaws(cp, _apex(0), C0)
    got = _run(laws(), [0.0, 0.0, -0.3, -0.3, -0.3, -0.3])
    assert [c.leg_damping for c in got] == [C0, C0 + offset_value(DROP_DAMP, -0.3), C0, C0, C0]
    # a downhill: its first apex is a drop (the drop's damping), then the slope law's
    n, dy = 3, -0.2
    got = _run(laws(n), [0.0] + [dy * i for i in range(1, 8)])
    s = [dy * min(k, n) / n for k in range(1, 7)]             # slope estimate at apex 2..7
    assert [c.leg_damping for c in got] == pytest.approx(
        [C0 + offset_value(DROP_DAMP, dy)] + [C0 + offset_value(DAMP, v) for v in s], rel=1e-12)
    # a step-up lowers it, never below 0
    up = _run(laws(), [0.0, 0.0, 0.4, 0.4])
    assert up[1].leg_damping == max(0.0, C0 + offset_value(DROP_DAMP, 0.4)) < C0


def test_an_unknown_estimate_is_refused_by_name():
    with pytest.raises(ParameterError, match="slope_estimate"):
        ControllerParams(slope_estimate="median")


def _speed_laws(slope_gains, n=2, k_r=0.0):
    # only k_xdot0 acts (the apexes run 0.1 m/s slow): theta_td rises by k_xdot0 * 0.1 per apex
    cp = ControllerParams(theta_td=1.17, r_vp=-0.3, xdot_des=5.0, theta_des=1.43, k_xdot0=0.2,
                          k_r=k_r, slope_gains=slope_gains, slope_window=n,
                          slope_estimate="consecutive")
    return ApexLaws(cp, _apex(0), C0)


def _slow(i, ground):
    return ApexInfo(i, 1.05 + ground, 4.9, 1.43, 0.42, ground, 1.43, 1.43, 0.42)


def test_the_slope_gains_act_on_a_slope_only():
    gains = (0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0)           # k_xdot0 + 0.3 u(s)
    for ground in ([0.0, 0.0, -0.3, -0.3, -0.3, -0.3], [0.0, 0.0, 0.05, 0.05, 0.05]):
        # a single drop or step-up: s = 0, the commands are those without slope gains
        a, b = _speed_laws(gains), _speed_laws((0.0,) * 7)
        for i, g in enumerate(ground[1:], start=1):
            assert a.on_apex(_slow(i, g)) == b.on_apex(_slow(i, g))
    n, dy = 2, -0.2
    laws = _speed_laws(gains, n)
    td = [laws.command.theta_td]
    for i in range(1, 8):
        td.append(laws.on_apex(_slow(i, dy * i)).theta_td)
    s = [0.0] + [dy * min(k, n) / n for k in range(0, 7)]  # slope estimate at apex 1..7
    u = [-v / 0.4 for v in s[1:]]
    assert list(np_diff(td)) == pytest.approx([0.1 * (0.2 + 0.3 * x) for x in u], abs=1e-14)
    # uphill the gains stay: u = 0 (no slope law was designed for it)
    laws = _speed_laws(gains, 1)
    up = [laws.on_apex(_slow(i, 0.1 * i)).theta_td for i in range(1, 5)]
    assert list(np_diff(up)) == pytest.approx([0.02] * 3, abs=1e-14)


def test_the_slope_gains_keep_k_r_non_negative_and_are_checked_by_name():
    # k_r + slope gain < 0 on the slope: eq. 4a's radius law sees k_r = 0, so |r_vp| relaxes
    # to |r_vp^DES| whatever the take-off pitch rate (here 0.1 rad/s off apex 0's)
    laws = _speed_laws((0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0), 1, k_r=0.05)
    for i in range(1, 30):
        c = laws.on_apex(ApexInfo(i, 1.05 - 0.4 * i, 4.9, 1.43, 0.42, -0.4 * i, 1.43, 1.43, 0.52))
    assert c.r_vp == pytest.approx(-0.3, abs=1e-6)
    with pytest.raises(ParameterError, match="slope_gains.*7 numbers"):
        ControllerParams(slope_gains=(0.0, 0.0, 0.0))
    with pytest.raises(ParameterError, match=r"slope_gains\[2\]"):
        ControllerParams(slope_gains=(0.0, 0.0, float("nan"), 0.0, 0.0, 0.0, 0.0))


def np_diff(x):
    return [b - a for a, b in zip(x, x[1:])]
