"""Index layout of the flat float64 arrays the numba kernel works on.

The kernel keeps its whole state in plain arrays so that one compiled code path
serves the in-process engine, the plant node and the benchmarks. Names here are
the only place the indices are written down; everything else imports them.
"""

# --- kernel state S -------------------------------------------------------
T, X, Y, TH, XD, YD, THD = 0, 1, 2, 3, 4, 5, 6
PHASE = 7            # 0 flight, 1 stance
FOOT_X, FOOT_Y = 8, 9
GROUND = 10          # ground height of the current step
GROUND_NEXT = 11     # ground height that becomes current at the next apex
STEP = 12            # step index i (step i: apex i -> apex i+1)
TAU = 13             # held hip torque (sampled mode) [N m]
THTD = 14            # commanded touch-down leg angle [rad]
RVP = 15             # VP radius in force [m] (signed)
THVP = 16            # VP angle in force [rad]
VPFRAME = 17         # 0 body frame (VP_A), 1 world frame (VP_B)
MID = 18             # 1 once the CoM rose (ydot > 0) in the current stance
AWAIT = 19           # 1 from an apex until the touch-down command is applied
DONE = 20            # 1 after a terminal event
DESC = 21            # 1 once the apex of the current flight has passed
T_APEX = 22          # time of the apex that started the current step
T_TD = 23            # touch-down time in the current step (-1 if none yet)
T_TO = 24            # take-off time in the current step (-1 if none yet)
THD_TO = 25          # trunk pitch rate at the last take-off
TO_REASON = 26       # reason code of the last take-off
# accumulators over the current step (reset at each apex); integrated with
# the stance ODE, so their order matches Z_ACC0.. below
ACC0 = 27
I_TH_STANCE = 27     # integral of theta over stance
IMP_Y = 28           # integral of GRF_y
IMP_XNEG = 29        # integral of min(GRF_x, 0)
IMP_XPOS = 30        # integral of max(GRF_x, 0)
W_SP_POS = 31
W_SP_NEG = 32
W_DP = 33
W_HIP_POS = 34
W_HIP_NEG = 35
N_ACC = 9
I_TH_FLIGHT = 36     # integral of theta over the flight parts of the step
PEAK_FY = 37
PEAK_FX = 38
MIN_FX = 39
VP_C = 40            # cos(theta_vp), sin(theta_vp): set with the command
VP_S = 41
TD_S = 42            # sin(theta_td): set with the command
N_S = 43

# --- model/simulation parameters P -----------------------------------------
P_M, P_J, P_L0, P_K, P_C, P_DH, P_G = 0, 1, 2, 3, 4, 5, 6
P_HMAX = 7           # largest integrator substep [s]
P_YMIN, P_YMAX = 8, 9          # safe CoM height above ground [m]
P_THMIN, P_THMAX = 10, 11      # safe trunk pitch [rad]
P_TSTEPMAX = 12      # longest allowed step [s]
P_CONT = 13          # 1: hip law evaluated inside the integrator (continuous mode)
P_TAUMAX = 14        # hip torque limit [N m]: a larger command is refused, never integrated
P_HCONT = 15         # continuous mode: extrapolation (Gragg-Bulirsch-Stoer) step [s]
P_PERIOD = 16        # control period 1 / control_rate [s] (sampled mode)
N_P = 17

# --- observation (what State.msg carries) ----------------------------------
O_T, O_PHASE, O_STEP = 0, 1, 2
O_X, O_Y, O_XD, O_YD, O_TH, O_THD = 3, 4, 5, 6, 7, 8
O_FX, O_FY, O_L, O_LD, O_LA, O_FAX, O_GX, O_GY, O_TAU, O_GROUND = (
    9, 10, 11, 12, 13, 14, 15, 16, 17, 18)
N_O = 19

# --- event rows E[j] = [type, reason, observation...] ----------------------
E_TYPE, E_REASON, E_TICK, E_OBS = 0, 1, 2, 3    # E_TICK: the tick whose interval holds it
N_E = 3 + N_O
MAX_EVENTS = 8

# event types and reasons (mirrors ContactEvent.msg)
EV_TOUCHDOWN, EV_TAKEOFF, EV_APEX, EV_FALL, EV_DAMPING = 0, 1, 2, 3, 4
R_NONE, R_LEG_LENGTH, R_GRF_ZERO, R_DAMPING = 0, 1, 2, 3
R_COM_LOW, R_COM_HIGH, R_PITCH, R_TRIP, R_TIME = 4, 5, 6, 7, 8

EVENT_NAMES = {EV_TOUCHDOWN: "touchdown", EV_TAKEOFF: "takeoff", EV_APEX: "apex",
               EV_FALL: "fall", EV_DAMPING: "damping_limit"}
REASON_NAMES = {R_NONE: "", R_LEG_LENGTH: "leg_length", R_GRF_ZERO: "grf_zero",
                R_DAMPING: "damping_limit", R_COM_LOW: "com_low", R_COM_HIGH: "com_high",
                R_PITCH: "pitch", R_TRIP: "trip", R_TIME: "step_time"}

FRAME_BODY, FRAME_WORLD = 0, 1

# why kernel.run_batch stopped a member (its code in the batch's int table)
RUN_APEX = 0         # at the end of the tick that holds its next apex: a command is due
RUN_END = 1          # a terminal event (fall, damping limit), now or before
RUN_FLUSH = 2        # the event or tick-record buffer is full, or the tick budget spent: call again
RUN_TORQUE = 3       # the sampled hip law asked for a torque beyond tau_max (not integrated)
RUN_AWAIT = 4        # a touch-down command is due and was not applied
RUN_IDLE = 5         # not active in this call
# columns of a batch's int table I[b] (kernel.run_batch)
I_ACTIVE, I_CODE, I_TICKS, I_NEV, I_NREC, I_MAXTICKS, I_APEX, I_TERMINAL, I_EACH = range(9)
N_I = 9

# --- apex laws: their parameters and state, C (core/apex.py) -----------------------
# one row per controller; written by ApexLaws, advanced by apex.apex_law at every apex
C_THTD0, C_RVP0, C_THVP0, C_FRAME, C_XDOT_DES, C_THETA_DES, C_LEG_C = range(7)
C_K = 7                  # the 7 law gains, in the order of params.LAW_GAINS
C_SG = 14                # their slope gains (ControllerParams.slope_gains)
C_OFF_THTD, C_OFF_THTD_SLOPE, C_OFF_RVP, C_OFF_THVP, C_OFF_LD, C_OFF_LD_DROP = (
    21, 24, 27, 30, 33, 36)                  # offset functions, 3 coefficients each
C_CONSECUTIVE = 39       # slope_estimate: 1 'consecutive', 0 'mean'
C_KYREF = 40             # ky_reference: KY_*
C_RVP_MAGNITUDE = 41     # r_vp_law: 1 'magnitude', 0 'literal'
C_BAR_STEP = 42          # theta_bar_window: 1 'step', 0 'stance'
C_VP_STANCE = 43         # theta_vp_window: 1 'stance', 0 'step'
C_THTD = 44              # eq. 3's state: the law's theta_td without the offsets
C_PREV_Y, C_PREV_XD, C_PREV_GROUND = 45, 46, 47   # the apex before
C_GROUND_BEFORE_PREV = 48
C_THD0 = 49              # the initial apex's pitch rate (eq. 4a's reference)
C_LAST_CHANGE = 50       # the perceived change of the apex before
C_CMD_STEP, C_CMD_THTD, C_CMD_RVP, C_CMD_THVP, C_CMD_C = 51, 52, 53, 54, 55   # in force
C_WINDOW = 56            # slope_window n
C_HEAD = 57              # where the oldest of the last n changes is
C_CHANGES = 58           # the last n changes (a ring of n); a row has C_CHANGES + n entries
KY_GROUND_NEXT, KY_GROUND_LAST, KY_WORLD, KY_SIGNED = 0, 1, 2, 3
KY_REFERENCES = {"ground_next": KY_GROUND_NEXT, "ground_last": KY_GROUND_LAST,
                 "world": KY_WORLD, "signed": KY_SIGNED}
