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


@njit(cache=True, error_model="numpy", inline="always")
def vp_direction(c_th, s_th, c_vp, s_vp, frame):
    """Unit vector CoM -> VP for r_vp > 0, from cos/sin of the pitch and of theta_vp."""
    if frame == FRAME_BODY:          # VP_A: the trunk axis rotated by theta_vp
        return c_th * c_vp - s_th * s_vp, s_th * c_vp + c_th * s_vp
    return -s_vp, c_vp               # VP_B: the world vertical rotated by theta_vp


@njit(cache=True, error_model="numpy")
def vp_position(x, y, th, r_vp, theta_vp, frame):
    """World position of the VP for CoM (x, y) and trunk pitch th."""
    ex, ey = vp_direction(cos(th), sin(th), cos(theta_vp), sin(theta_vp), frame)
    return x + r_vp * ex, y + r_vp * ey


@njit(cache=True, error_model="numpy", inline="always")
def leg_vector(x, y, th, foot_x, foot_y, d_hip):
    """cos and sin of the pitch, the hip, the leg length and unit vector foot -> hip."""
    c_th, s_th = cos(th), sin(th)
    hx = x - d_hip * c_th
    hy = y - d_hip * s_th
    dx = hx - foot_x
    dy = hy - foot_y
    l = sqrt(dx * dx + dy * dy)
    return c_th, s_th, hx, hy, l, dx / l, dy / l


@njit(cache=True, error_model="numpy", inline="always")
def vp_torque_on_leg(x, y, foot_x, foot_y, ux, uy, l, f_axial, r_vp, ex, ey):
    """tau = l F_a b / a for the leg (unit u foot->hip, length l) and VP direction e."""
    wx = x + r_vp * ex - foot_x      # r_FV
    wy = y + r_vp * ey - foot_y
    a = wx * ux + wy * uy            # component along the leg
    b = -wx * uy + wy * ux           # component along n
    return l * f_axial * b / a


@njit(cache=True, error_model="numpy")
def vp_hip_torque(x, y, th, foot_x, foot_y, f_axial, r_vp, theta_vp, frame, d_hip):
    """Hip torque [N m] (trunk on leg, CCW positive) that aims the GRF at the VP."""
    c_th, s_th, hx, hy, l, ux, uy = leg_vector(x, y, th, foot_x, foot_y, d_hip)
    ex, ey = vp_direction(c_th, s_th, cos(theta_vp), sin(theta_vp), frame)
    return vp_torque_on_leg(x, y, foot_x, foot_y, ux, uy, l, f_axial, r_vp, ex, ey)


@njit(cache=True, error_model="numpy")
def sampled_hip_torque(obs, r_vp, theta_vp, frame, d_hip):
    """What the controller sends for one tick: the VP law at the sampled state, 0 in flight."""
    if obs[O_PHASE] < 0.5:
        return 0.0
    return vp_hip_torque(obs[O_X], obs[O_Y], obs[O_TH], obs[O_FX], obs[O_FY],
                         obs[O_FAX], r_vp, theta_vp, frame, d_hip)
