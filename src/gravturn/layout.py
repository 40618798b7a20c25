"""The numbers every kernel and its callers agree on, in one module that imports nothing: the
slots of the packed parameter vector, the method and status codes of the step loops, the
layout of their job vector, the event types and the columns of the event table, and the
columns of the lane and batch results.

The kernels read these as module constants (numba compiles them as literals); the modules that
define the meaning of each (:mod:`gravturn.dynamics` packs the parameters,
:mod:`gravturn.series.job` makes the job, :mod:`gravturn.series.event_location` the event
table) re-export them.
"""

# Slots of the packed parameter vector (gravturn.dynamics.pack): the arc's engine, mass and
# aerodynamics, gravity, the atmosphere, the variables of methods I and II (eqs 11-15, 23-24)
# and their matrices b_ij, f_ij (eq 13)
I_T, I_C, I_M0, I_T0, I_KA, I_A, I_B, I_CAE, I_SAE, I_G, I_ELL, I_Z0, I_X0, I_VSTAR, I_AW = range(15)
I_B11, I_B12, I_B21, I_B22, I_F11, I_F12, I_F21, I_F22 = range(15, 23)
# lift-off phases: gamma* of the start from rest; rail direction and rail start point
I_GSTAR, I_RCOS, I_RSIN, I_RX, I_RZ, I_GCOS, I_GSIN = range(23, 30)
# linear schedules (gravturn.Stage interpolate = "linear"): I_VARY is 1.0 if a rate is not
# zero; the rates of thrust (N/s) and flow (kg/s^2); alpha and alpha + eps at the arc start
# (rad) and their rates (rad/s); cd and cl (to form A, B of eq 3b at any alpha)
I_VARY, I_DT, I_DC, I_AL, I_DAL, I_AE, I_DAE, I_CD, I_CL = range(30, 39)
# the round earth (gravturn.Environment earth = "round"): its gravitational parameter (0 on a
# flat earth, which the kernels test), radius and rotation rate
I_MU, I_RAD, I_OM = range(39, 42)
# the air beyond the paper's and the thrust against ambient pressure
# (gravturn.model.atmosphere): I_ATM 0 for the paper's air (eq 4b, no exit area), 1 for the
# exponential atmosphere with an exit area, 2 for the standard atmosphere's layers; the
# layer's density factor, base geopotential and geometric altitudes, k1, k2, a, the exponent
# of density; the exit area (0 on a coast) and exit area times the base pressure (N)
I_ATM, I_RB, I_HB, I_ZB, I_K1, I_K2, I_LA, I_ER, I_XA, I_PA = range(42, 52)
# the index of the arc's layer in the standard atmosphere's table
I_LAYER = 52
# where the tangent table of a column kernel starts (gravturn.engine.columns: the number of
# tangent columns, then the parameter seeds of each); 0 for a flight without one
I_TANGENTS = 53
# the base pressure of the arc's layer in the standard atmosphere (Pa; I_PA = I_XA * I_PB:
# the kernels of the layered air with a loss form that product themselves, so that a
# derivative along the exit area is one constant seed on I_XA whatever the layer)
I_PB = 54
N_PARAMS = 55
#: The column of a step loop segment's meta row (start, signed step, error, ...) that holds
#: the index of the layer its coefficients were made in (gravturn.series.tangents).
META_LAYER = 3
# An arc in the standard atmosphere (I_ATM 2) carries the table of its layers after the
# N_PARAMS slots, a row of L_COLUMNS each: the layer's bottom and top (geometric, m), its
# density factor, base geopotential and geometric altitudes, k1, k2, a, the exponent of
# density, and its base pressure (gravturn.model.atmosphere.Layer); the step loop
# moves the arc from layer to layer where its altitude crosses a boundary (an event whose
# terminal column is E_SWITCH).
L_ZLO, L_ZHI, L_RB, L_HB, L_ZB, L_K1, L_K2, L_LA, L_ER, L_PB = range(10)
L_COLUMNS = 10
#: The earth radius of the standard atmosphere's geopotential altitude ``H = R0 z/(R0 + z)``,
#: m (U.S. Standard Atmosphere 1976), which the kernels of the layered atmosphere read.
US76_R0 = 6356766.0

# Statuses of the step loops (mapped to gravturn.Status by the caller): DONE reached s_end;
# EVENT a terminal event ended it; NONFINITE a coefficient was not finite (e.g. speed zero);
# COLLAPSE the step fell below 1e-13 of the span; MAX_STEPS the step budget was spent.
DONE, EVENT, NONFINITE, COLLAPSE, MAX_STEPS = 0, 1, 2, 3, 4

# Method codes: the series methods I, II, III, the rail and the start from rest (codes 4 and 5
# use the physical variables of method III).
METHOD_I, METHOD_II, METHOD_III, RAIL, REST = 1, 2, 3, 4, 5
#: The kernel code of each series method's name.
SERIES_CODES = {"III": METHOD_III, "I": METHOD_I, "II": METHOD_II}

# The job vector of the step loops (gravturn.series.job.make_job): start and end of the
# independent variable, tolerance, order, step budget, event samples per step, first-arc flag,
# the 4 error floors.
J_S0, J_S1, J_TOL, J_ORDER, J_MAX_STEPS, J_SAMPLES, J_FIRST, J_FLOOR = range(8)
JOB_SIZE = J_FLOOR + 4

# Event types (the value function whose sign change is the event)
EV_ALTITUDE, EV_VERTICAL_SPEED, EV_PATH_ANGLE, EV_SPEED_SIGN, EV_SPEED, EV_RAIL_DISTANCE = range(6)

# Columns of the event table given to the step loops: the event, and, for events whose
# function is a linear functional of the series rows (sign-equivalent to the event function),
# its weights on rows 0..3, on the speed row W[2] and a constant: g = sum a_i C[i] + aw W[2] + c.
E_TYPE, E_LEVEL, E_DIR, E_TERM, E_A0, E_A1, E_A2, E_A3, E_AW, E_C, E_POLY = range(11)
EV_COLUMNS = 11
#: The terminal column of an event that ends a series step to switch the arc's layer (of the
#: standard atmosphere: its boundaries, direction -1 the bottom, +1 the top, along the
#: integration) and goes on: no record, no stop.
E_SWITCH = 2.0
#: The level of a boundary a layer does not have (the bottom of the lowest, the top of the
#: highest): never crossed, and finite (no inf - inf in an event function).
NO_BOUNDARY = 1.0e300

#: Direction code of the ground event: falling (as -1), and a flight that starts exactly on the
#: ground and moves below it hits it at its start (the one zero at the start that counts).
DIR_GROUND = -2.0

# Columns of the lane results of gravturn.series.lanes.propagate_lanes; lane statuses beyond
# the loops': REDO (the lane recorded more events than a lane keeps, 8: run it alone) and
# RUNNING (still flying).
R_STATUS, R_STEPS, R_S, R_Q0, R_ERR, R_EVENT = 0, 1, 2, 3, 7, 8
REDO = -2
RUNNING = -1
#: The step's code (gravturn.series.stepping.advance) for a full table of recorded events:
#: the step loop grows the table and takes the same step again (a lane: REDO).
FULL = -3

# The spec vector (int64) of the lane and batch loops (gravturn.series.batch.batch_spec): the
# addresses of the method's coefficient kernel and of its lane kernel (0: none), the method
# code, the lane width (1: every row alone) and whether the batch's start states are polar
# (x, z, speed, gamma_deg).
K_KERNEL, K_LANE_KERNEL, K_METHOD, K_WIDTH, K_POLAR = range(5)
K_SIZE = 5

# Columns of the output of gravturn.series.batch.propagate_batch.
B_STATUS, B_STEPS, B_S, B_X, B_Z, B_U, B_W, B_ERR, B_T, B_EVENT = range(10)
B_COLUMNS = 10

__all__ = [n for n in dir() if n[:1].isupper()]
