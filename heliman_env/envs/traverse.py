"""HeliMan/Traverse-v0: traverse a straightened aircraft along the track into the hangar."""

from __future__ import annotations

from . import kernels as K
from .base import HeliManEnv, HeliManVectorEnv
from .core import TaskSpec
from .docs import ARGUMENTS_DOC, REWARD_DOC, action_space_doc, observation_space_doc

TRAVERSE = TaskSpec(
    kind=K.KIND_TRAVERSE, name="traverse", episode_time=150.0, start_x=(-0.5, 0.5), start_y=(-0.1, 0.1),
    start_heading_deg=(-1.0, 1.0), start_castor_deg=(0.0, 0.0), start_castor_mode=1, goal="stow",
    hold_time=0.0,
)  # fmt: skip

_DOC = f"""
## Description
The aircraft starts aligned on the track near the landing spot (small errors), tail wheel locked, probe
held by the RSD. The controller traverses it along the track, through the 5 m hangar door, and stows it
at the stow pose (c.m. x = 18 m, y = 0, heading 0) within 0.15 m and 1 deg, stopped (speed < 0.02 m/s,
yaw rate < 0.01 rad/s). The folded outline (12.47 m x 3.26 m) passes the door with 0.87 m each side when
centred. The plant is the full HeliMan model (heliman_env.model.Plant).

## Action Space
{action_space_doc()}

## Observation Space
{observation_space_doc()}

## Rewards
{REWARD_DOC}
The shaping potential is Phi = -(|x_goal - x|/18 m + |y|/0.5 m + |heading error|/5 deg).

## Starting State
c.m. x ~ U(-0.5, 0.5) m, y ~ U(-0.1, 0.1) m, heading ~ U(-1, 1) deg, castor at 0 deg and locked, at rest,
claw under the probe. Disturbances and randomisation as configured.

## Episode End
Termination: success (stowed and stopped), or failure: any point of the folded outline touches the hangar
door frame or a hangar wall ("hangar_collision") or leaves the deck ("off_deck"). Truncation: 150 s
(1500 steps).

## Arguments
{ARGUMENTS_DOC}

## Version History
- v0: first release (HeliMan-Gym 0.1).
"""


class TraverseEnv(HeliManEnv):
    spec_task = TRAVERSE


class TraverseVectorEnv(HeliManVectorEnv):
    spec_task = TRAVERSE


TraverseEnv.__doc__ = "Traverse an aligned aircraft into the hangar and stow it (single env)." + _DOC
TraverseVectorEnv.__doc__ = "Traverse, native vector env: N aircraft in one batched plant." + _DOC
