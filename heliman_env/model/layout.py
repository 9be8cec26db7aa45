"""Memory layout of the batched plant: column indices into its per-env float64 arrays.

The compiled step reads and writes plain 2-D arrays (one row per aircraft) so that it holds no Python
objects; these module-level integers are compile-time constants to numba. `Plant` exposes the same data
under physical names, and the public measurement vector of `readout.py` (its own named columns) is what
tasks, controllers and views read, so nothing outside the model needs these indices.
"""

from __future__ import annotations

MAX_TIRES = 6  # single or dual wheels at each of the three stations
MAX_LOCK_ANGLES = 4
N_STATIONS = 3  # main left, main right, tail (castor)
STATION_MAIN_LEFT, STATION_MAIN_RIGHT, STATION_TAIL = 0, 1, 2

# ---- integrated state y (RK4) -------------------------------------------------------------------
Y_X, Y_Y, Y_PSI, Y_GAMMA = 0, 1, 2, 3  # q: c.m. position (deck), heading, castor angle
Y_XD, Y_YD, Y_PSID, Y_GAMMAD = 4, 5, 6, 7  # q'
Y_CLAW_X, Y_CLAW_Y = 8, 9  # RSD claw position, deck frame
Y_TIRE_D = 10  # lateral tire deflections, MAX_TIRES entries
Y_TIRE_Z = Y_TIRE_D + MAX_TIRES  # rolling-resistance (pre-rolling) deflections, tire.py, MAX_TIRES entries
NY = Y_TIRE_Z + MAX_TIRES

# ---- discrete per-env state, stored after y in the same state row --------------------------------
S_CLAW_VX = NY  # claw velocity at the start of the step (the kinematic RSD), deck frame
S_CLAW_VY = NY + 1
S_TIME = NY + 2  # env time, s
S_LOCK_ENGAGED = NY + 3  # 1.0 when the castor is held by its lock at the selected angle
S_MODE = NY + 4  # castor mode last applied (0 free, k: lock angle k-1)
S_LOADS_CASTOR = NY + 5  # castor angle at which the tire loads were last solved (integrator.update_tire_loads)
S_STEP_PROPOSAL = NY + 6  # the adaptive integrator's next internal step, s (adaptive.py; 0: none yet, rk4 ignores it)
S_STEP_LIMIT = NY + 7  # the adaptive integrator's memory of its last rejected step, s (0: none)
# the ship's kinematics at the last time they were evaluated (ship_motion.cached_kinematics): RK4 reads them
# at three distinct times per step (its two mid stages and the tire loads share theirs); 0 in S_SHIP_VALID:
# none yet (a reset or restore clears it with the row)
S_SHIP_VALID = NY + 8
S_SHIP_TIME = NY + 9
S_SHIP_K0 = NY + 10  # SHIP_KINEMATICS entries
SHIP_KINEMATICS = 16
NS = S_SHIP_K0 + SHIP_KINEMATICS

# ---- per-tire derived properties (change per step only with deck motion) --------------------------
T_LOAD, T_DZ, T_STIFFNESS, T_LU, T_LY, T_CORNERING = 0, 1, 2, 3, 4, 5
NT = 6

# ---- per-env parameters ------------------------------------------------------------------------
_names = """
MASS_H INERTIA_H MASS_C INERTIA_C GRAVITY CM_HEIGHT
R_BH_X R_BH_Y R_BC_X R_BC_Y PROBE_X PROBE_Y
CPX_X CPX_Y CPY_X CPY_Y DRAG_AREA_X DRAG_AREA_Y AIR_DENSITY SHIP_VX SHIP_VY
JOINT_FRICTION KINGPIN_RADIUS JOINT_SMOOTHING JOINT_DAMPING KINGPIN_INCLINATION CASTOR_TRAIL
N_LOCKS LOCK_0 LOCK_1 LOCK_2 LOCK_3 LOCK_CAPTURE LOCK_SIDE_LOAD_LIMIT
MU MU_RR SIDE_LOAD_MODEL AXLE_FRICTION AXLE_RADIUS SIDE_LOAD_COEFFICIENT
PROBE_SOFT_X PROBE_SOFT_Y PROBE_CLEAR_X PROBE_CLEAR_Y PROBE_STIFF_X PROBE_STIFF_Y PROBE_DAMP_X PROBE_DAMP_Y
RSD_FORCE_MAX RSD_VMAX_X RSD_VMAX_Y RSD_AMAX_X RSD_AMAX_Y RSD_X_MIN RSD_X_MAX RSD_Y_MIN RSD_Y_MAX FLOAT_TAU
TAIL_PROBE_X TAIL_PROBE_Y TAIL_PROBE_K TAIL_PROBE_C
DECK_MOTION ROLL_A0 ROLL_A1 ROLL_A2 ROLL_W0 ROLL_W1 ROLL_W2 ROLL_P0 ROLL_P1 ROLL_P2
PITCH_A0 PITCH_A1 PITCH_A2 PITCH_W0 PITCH_W1 PITCH_W2 PITCH_P0 PITCH_P1 PITCH_P2
SHIP_MOTION SHIP_NC SHIP_T0 MOTION_CENTRE_X MOTION_CENTRE_Y MOTION_CENTRE_Z
HANGAR_SHELTER FADE FADE_T0 FADE_T1
ENABLE_TIRES ENABLE_DRAG ENABLE_PROBE ENABLE_JOINT_FRICTION
N_TIRES
OUTLINE_NOSE OUTLINE_TAIL OUTLINE_HALF_WIDTH
DECK_X0 DECK_X1 DECK_Y0 DECK_Y1 HANGAR_DOOR_X HANGAR_BACK_X HANGAR_HALF_DOOR HANGAR_HALF_WIDTH
""".split()
for _i, _n in enumerate(_names):
    globals()["P_" + _n] = _i
P_TIRE0 = len(_names)
# per-tire block: body (0 helicopter, 1 castor), position in its body frame (m), Smiley-Horne spec,
# lateral damping (N s/m), its gear station (0 main left, 1 main right, 2 tail) and its share of the
# station's load (1 / tires at the station), and the pre-rolling stiffness sigma_0 (N/m) and damping
# sigma_1 (N s/m) of its rolling resistance (tire.py, Eq 16)
(TIRE_BODY, TIRE_X, TIRE_Y, TIRE_WIDTH, TIRE_RADIUS, TIRE_P0, TIRE_PR, TIRE_CTZ, TIRE_TAU, TIRE_DAMPING,
 TIRE_STATION, TIRE_SHARE, TIRE_RR_STIFFNESS, TIRE_RR_DAMPING) = range(14)
TIRE_STRIDE = 14
# ship motion (ship_motion.py): harmonic components after the tires, each its angular frequency (rad/s) then
# the (cos, sin) coefficients of surge, sway, heave (m), roll, pitch, yaw (rad)
MAX_SHIP_COMPONENTS = 128
SHIP_COMPONENT_STRIDE = 13
P_SHIP_C0 = P_TIRE0 + MAX_TIRES * TIRE_STRIDE
NP = P_SHIP_C0 + MAX_SHIP_COMPONENTS * SHIP_COMPONENT_STRIDE
PARAM_NAMES = tuple(_names)

SIDE_LOAD_MODELS = ("none", "axle", "quadratic")
"""Rolling resistance growing with side load (P_SIDE_LOAD_MODEL is the index): none, Eq 42's axle friction,
or the side-force-squared hysteresis form (tire.side_load_resistance)."""

# ---- per-env inputs -------------------------------------------------------------------------------
U_RSD_VX, U_RSD_VY = 0, 1  # commanded claw velocity, deck frame, m/s
U_FLOAT = 2  # > 0.5: lateral float engaged
U_CASTOR_MODE = 3  # 0 free, k >= 1: lock at lock angle k-1
U_WIND_X, U_WIND_Y = 4, 5  # true wind, deck frame, m/s (the ship velocity is a parameter)
U_PROBE_FORCE_MODE = 6  # > 0.5: the probe force is prescribed (U_PROBE_FX/FY) instead of the RSD
U_PROBE_FX, U_PROBE_FY = 7, 8  # deck frame, N
U_TAIL_PROBE = 9  # > 0.5: tail probe engaged in the deck track
# gusts on the mean wind U_WIND_*: per deck axis a sum of sinusoids (wind.py), amplitude m/s, rad/s, rad
U_GUSTS = 10  # > 0.5: the gust terms below are added
U_GUST_A = 11  # GUST_COMPONENTS amplitudes
U_GUST_W = U_GUST_A + 3  # angular frequencies
U_GUST_PX = U_GUST_W + 3  # phases, deck x
U_GUST_PY = U_GUST_PX + 3  # phases, deck y
NU = U_GUST_PY + 3
GUST_COMPONENTS = 3

# ---- per-env outputs, written at the end of each step ---------------------------------------------
_out = """
PROBE_FX PROBE_FY PROBE_FX_H PROBE_FY_H PROBE_DX PROBE_DY PROBE_FORCE
JOINT_FX JOINT_FY JOINT_MOMENT LOCK_SIDE_LOAD
DRAG_X_H DRAG_Y_H TAIL_PROBE_FY
QDD_X QDD_Y QDD_PSI QDD_GAMMA
CLAW_VX CLAW_VY FORCE_LIMITED TRAVEL_HIT_X TRAVEL_HIT_Y LOCK_OVERLOAD
ROLL PITCH HEAVE SPECIFIC_FX_H SPECIFIC_FY_H SPECIFIC_FZ
PROBE_X PROBE_Y CLEARANCE CLEARANCE_OBSTACLE
PEAK_PROBE_FORCE
""".split()
for _i, _n in enumerate(_out):
    globals()["O_" + _n] = _i
O_TIRE0 = len(_out)
# per-tire block of outputs
TO_FZ, TO_FX, TO_FY, TO_D, TO_DRATE, TO_SLIP, TO_SLIDING, TO_Z = range(8)
TO_STRIDE = 8
NO = O_TIRE0 + MAX_TIRES * TO_STRIDE
OUTPUT_NAMES = tuple(_out)

# ---- per-env readout: the public measurement vector (readout.py fills it) ---------------------------
MEASUREMENTS: tuple[tuple[str, str, str], ...] = (
    ("time", "s", "simulated time of the env"),
    ("x", "m", "c.m. x, deck frame"),
    ("y", "m", "c.m. y, deck frame"),
    ("heading", "rad", "heading psi (not wrapped)"),
    ("castor_angle", "rad", "castor angle gamma relative to the helicopter, wrapped to [-pi, pi), 0 = trailing"),
    ("vx", "m/s", "c.m. velocity, deck x"),
    ("vy", "m/s", "c.m. velocity, deck y"),
    ("forward_speed", "m/s", "c.m. velocity along the helicopter x axis"),
    ("side_speed", "m/s", "c.m. velocity along the helicopter y axis"),
    ("speed", "m/s", "c.m. speed over the deck"),
    ("yaw_rate", "rad/s", "heading rate"),
    ("castor_rate", "rad/s", "castor angle rate"),
    ("probe_x", "m", "main probe, deck x"),
    ("probe_y", "m", "main probe, deck y"),
    ("main_axle_x", "m", "centre of the main wheels' contact points, deck x"),
    ("main_axle_y", "m", "centre of the main wheels' contact points, deck y (the point the aircraft pivots about)"),
    ("probe_dx", "m", "claw minus probe, deck x"),
    ("probe_dy", "m", "claw minus probe, deck y"),
    ("probe_fx", "N", "probe force on the helicopter, deck x"),
    ("probe_fy", "N", "probe force on the helicopter, deck y"),
    ("probe_fx_h", "N", "probe force on the helicopter, helicopter x"),
    ("probe_fy_h", "N", "probe force on the helicopter, helicopter y"),
    ("probe_force", "N", "probe force magnitude"),
    ("peak_probe_force", "N", "largest probe force magnitude over the physics steps of the last step (at a reset:"
     " probe_force)"),
    ("claw_x", "m", "RSD claw, deck x"),
    ("claw_y", "m", "RSD claw, deck y"),
    ("claw_vx", "m/s", "RSD claw velocity, deck x (after float, limits and yield)"),
    ("claw_vy", "m/s", "RSD claw velocity, deck y"),
    ("castor_mode", "-", "castor mode applied: 0 free, k lock angle k-1"),
    ("castor_locked", "-", "1 while the lock is engaged"),
    ("lock_armed", "-", "1 while a lock is selected but not yet engaged"),
    ("float", "-", "1 while the lateral float is engaged"),
    ("wind_x_h", "m/s", "apparent wind (true wind minus ship velocity), helicopter x"),
    ("wind_y_h", "m/s", "apparent wind, helicopter y"),
    ("roll", "rad", "deck roll"),
    ("pitch", "rad", "deck pitch"),
    ("heave", "m", "the ship's heave at its motion centre (0 without ship motion)"),
    ("specific_force_x_h", "m/s^2", "in-plane specific force (gravity less the ship's acceleration) at the c.m., "
     "helicopter x"),
    ("specific_force_y_h", "m/s^2", "in-plane specific force at the c.m., helicopter y"),
    ("specific_force_z", "m/s^2", "specific force normal to the deck at the c.m. (-g on a still deck)"),
    ("clearance", "m", "signed clearance of the folded outline to the deck edges and the hangar"),
    ("clearance_obstacle", "-", "index of the nearest boundary segment (geometry.OBSTACLE_NAMES)"),
    ("force_limited", "-", "1 if the RSD yielded at its force limit during the last step"),
    ("travel_limit_hit", "-", "1 if the claw was stopped at a travel limit during the last step"),
    ("lock_overload", "-", "1 if the lock side load exceeded its limit during the last step"),
    ("lock_side_load", "N", "side load the lock carries, referred to the tail tires"),
    ("max_side_force_ratio", "-", "largest |F_y| / (mu F_z) over the tires"),
    ("tires_sliding", "-", "number of tires at their friction limit"),
    ("finite", "-", "1 while the integrated state is finite"),
)
"""(name, unit, meaning) of the scalar columns of the plant's readout (readout.py), in column order."""

for _i, _m in enumerate(MEASUREMENTS):
    globals()["R_" + _m[0].upper()] = _i
R_SIDE_FORCE_RATIO = len(MEASUREMENTS)  # MAX_TIRES columns: signed F_y / (mu F_z) per tire
R_SLIDING = R_SIDE_FORCE_RATIO + MAX_TIRES  # MAX_TIRES columns: 1 where the tire is at its friction limit
NR = R_SLIDING + MAX_TIRES

# ---- per-env workspace (no allocation in the step) ------------------------------------------------
W_K1 = 0
W_K2 = NY
W_K3 = 2 * NY
W_K4 = 3 * NY
W_YTMP = 4 * NY
W_Y0 = 5 * NY
W_MAT = 6 * NY  # 6 x 8 augmented matrix (two right-hand sides)
# the adaptive integrator (adaptive.py): the end-of-step derivative, the trial state row, and its counters
W_K5 = W_MAT + 48
W_TRIAL = W_K5 + NY  # NS entries: a whole state row
W_STATS = W_TRIAL + NS
STAT_EVALUATIONS, STAT_ACCEPTED, STAT_REJECTED = 0, 1, 2  # counts since the plant was built
STAT_LIMITING = 3  # NY counts: the state component whose error estimate was the largest, per attempted step
NSTATS = STAT_LIMITING + NY
NW = W_STATS + NSTATS
