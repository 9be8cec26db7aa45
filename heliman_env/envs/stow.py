"""HeliMan/Stow-v0: straighten a landed aircraft, then traverse it into the hangar, in one episode."""

from __future__ import annotations

from . import kernels as K
from .base import HeliManEnv, HeliManVectorEnv
from .core import TaskSpec
from .docs import ARGUMENTS_DOC, REWARD_DOC, action_space_doc, observation_space_doc

STOW = TaskSpec(
    kind=K.KIND_STOW, name="stow", episode_time=250.0, start_x=(-1.0, 1.0), start_y=(-1.0, 1.0),
    start_heading_deg=(-30.0, 30.0), start_castor_deg=(-180.0, 180.0), start_castor_mode=0, goal="stow",
    hold_time=0.0,
)  # fmt: skip

_DOC = f"""
## Description
The whole deck-handling job: the aircraft starts as in Straighten-v0 (yawed, offset, castor anywhere and
free) and must end stowed in the hangar as in Traverse-v0 (c.m. x = 18 m, y = 0, heading 0, within
0.15 m and 1 deg, stopped). The plant is the full HeliMan model (heliman_env.model.Plant).

## Action Space
{action_space_doc()}

## Observation Space
{observation_space_doc()}

## Rewards
{REWARD_DOC}
The shaping potential is Phi = -(|x_goal - x|/18 m + |y|/0.5 m + |heading error|/15 deg + (1 - cos castor)/2).

## Starting State
As Straighten-v0: x ~ U(-1, 1) m, y ~ U(-1, 1) m, heading ~ U(-30, 30) deg, castor ~ U(-180, 180) deg, free.

## Episode End
Termination: success (stowed and stopped) or failure ("off_deck", "hangar_collision"). Truncation: 250 s
(2500 steps).

## Arguments
{ARGUMENTS_DOC}

## Version History
- v0: first release (HeliMan-Gym 0.1).
"""


class StowEnv(HeliManEnv):
    spec_task = STOW


class StowVectorEnv(HeliManVectorEnv):
    spec_task = STOW


StowEnv.__doc__ = "Straighten and traverse into the hangar in one episode (single env)." + _DOC
StowVectorEnv.__doc__ = "Stow, native vector env: N aircraft in one batched plant." + _DOC
