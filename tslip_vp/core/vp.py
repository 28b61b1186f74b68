"""Virtual point (VP) hip law: the hip torque that makes the GRF point at the VP.

Paper eq. (1): with the axial leg force F_a known, the tangential force F_t is
chosen so that F_a u + F_t n is parallel to r_FV (foot -> VP). Writing
r_FV = a u + b n in the leg frame (u foot->hip, n = u rotated +90 deg) gives
F_t = F_a b / a, and the torque of the trunk on the leg is tau = l F_t.
Conventions: CONVENTIONS.md.
"""
from math import cos, sin, sqrt, pi

from numba import njit

from .layout import FRAME_BODY, O_PHASE, O_X, O_Y, O_TH, O_FX, O_FY, O_FAX


@njit(cache=True)
def vp_position(x, y, th, r_vp, theta_vp, frame):
    """World position of the VP for CoM (x, y) and trunk pitch th."""
    if frame == FRAME_BODY:
        ang = th + theta_vp          # VP_A: along the trunk axis, rotated by theta_vp
    else:
        ang = 0.5 * pi + theta_vp    # VP_B: along the world vertical, rotated by theta_vp
    return x + r_vp * cos(ang), y + r_vp * sin(ang)


@njit(cache=True)
def vp_hip_torque(x, y, th, foot_x, foot_y, f_axial, r_vp, theta_vp, frame, d_hip):
    """Hip torque [N m] (trunk on leg, CCW positive) that aims the GRF at the VP."""
    hx = x - d_hip * cos(th)
    hy = y - d_hip * sin(th)
    dx = hx - foot_x
    dy = hy - foot_y
    l = sqrt(dx * dx + dy * dy)
    ux = dx / l
    uy = dy / l
    vx, vy = vp_position(x, y, th, r_vp, theta_vp, frame)
    wx = vx - foot_x
    wy = vy - foot_y
    a = wx * ux + wy * uy            # component of r_FV along the leg
    b = -wx * uy + wy * ux           # component along n
    return l * f_axial * b / a


@njit(cache=True)
def sampled_hip_torque(obs, r_vp, theta_vp, frame, d_hip):
    """What the controller sends for one tick: the VP law at the sampled state, 0 in flight."""
    if obs[O_PHASE] < 0.5:
        return 0.0
    return vp_hip_torque(obs[O_X], obs[O_Y], obs[O_TH], obs[O_FX], obs[O_FY],
                         obs[O_FAX], r_vp, theta_vp, frame, d_hip)
