"""The documented SH-60B-class values (heliman_env/data/aircraft/sh60b.toml, heliman_env/data/decks/frigate.toml;
docs/model.md "Static loads") that the hand calculations of the whole-plant behaviour tests use (test_statics,
test_tow, test_castor, test_rsd, test_batches; test_statics checks them against the packaged files), and the
helpers those tests share.
"""

from __future__ import annotations

import math

from heliman_env.model import Plant

# ---- the documented SH-60B-class values the hand calculations use (heliman_env/data/aircraft/sh60b.toml,
# ---- heliman_env/data/decks/frigate.toml; docs/model.md "Static loads") -------------------------------
M_HELI = 8940.0  # kg, helicopter body
M_CASTOR = 60.0  # kg, castor assembly
M_TOTAL = M_HELI + M_CASTOR
X_MAIN, Y_MAIN = 1.50, 1.395  # main wheels: 1.50 m ahead of the c.m., track 2.79 m
X_PIVOT = -3.33  # castor pivot B behind the c.m.
TRAIL = 0.20  # tail axle behind the pivot
CASTOR_CM_AFT = 0.10  # castor c.m. behind the pivot
Y_TAIL = 0.22  # dual tail tires 0.44 m apart
X_PROBE = 0.10  # main probe ahead of the c.m.
MU_RR, X_BREAKAWAY, TAU_PRE_ROLLING = 0.025, 0.01, 0.2  # rolling resistance, breakaway distance m, damping s
RHO, AREA_X = 1.225, 6.0  # air density, longitudinal drag area C_D A
K_SOFT, CLEARANCE, DAMPING = 5.0e4, 0.010, 2.0e4  # probe (isotropic)
F_RSD_MAX = 25_000.0
TAU_FLOAT = 0.5
G = 9.81


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


# ======================================================================================= 3. castor
def tow(plant: Plant, vx: float, seconds: float) -> None:
    plant.set_rsd_velocity(vx, 0.0)
    plant.step(round(seconds / plant.dt))
