"""HeliMan/Straighten-v0: align a landed, yawed aircraft with the deck track."""

from __future__ import annotations

from . import kernels as K
from .base import HeliManEnv, HeliManVectorEnv
from .core import TaskSpec
from .docs import ARGUMENTS_DOC, REWARD_DOC, action_space_doc, observation_space_doc

STRAIGHTEN = TaskSpec(
    kind=K.KIND_STRAIGHTEN, name="straighten", episode_time=120.0, start_x=(-1.0, 1.0), start_y=(-1.0, 1.0),
    start_heading_deg=(-30.0, 30.0), start_castor_deg=(-180.0, 180.0), start_castor_mode=0, goal="straight",
)  # fmt: skip

_DOC = f"""
## Description
A helicopter has landed near the landing spot (x = 0) with a heading error and a lateral offset, its probe
held by the RSD claw. The controller moves the claw (fore-aft and lateral velocity), floats it and steps
the castor mode to bring the aircraft straight on the track: heading within 1 deg, the probe within 5 cm
of the centreline, the castor trailing, and the tire side forces relieved, all held for 2 s. The plant is
the full HeliMan model (heliman_env.model.Plant). Pushing a free-castored aircraft forward from a probe
behind its main gear is directionally unstable; towing it aft aligns it.

## Action Space
{action_space_doc()}

## Observation Space
{observation_space_doc()}

## Rewards
{REWARD_DOC}
The shaping potential is Phi = -(|heading error|/30 deg + |probe y|/1 m + (1 - cos castor)/2).

## Starting State
c.m. x ~ U(-1, 1) m, y ~ U(-1, 1) m, heading ~ U(-30, 30) deg, castor angle ~ U(-180, 180) deg, castor
free, at rest, claw under the probe. Disturbances and randomisation as configured.

## Episode End
Termination: success (above), or failure: any point of the folded outline leaves the deck
("off_deck") or touches the hangar face or walls ("hangar_collision"). Truncation: 120 s (1200 steps).
`info["is_success"]` and `info["failure"]` tell which.

## Arguments
{ARGUMENTS_DOC}

## Version History
- v0: first release (HeliMan-Gym 0.1).
"""


class StraightenEnv(HeliManEnv):
    spec_task = STRAIGHTEN


class StraightenVectorEnv(HeliManVectorEnv):
    spec_task = STRAIGHTEN


StraightenEnv.__doc__ = "Straighten a yawed aircraft on the deck track (single env)." + _DOC
StraightenVectorEnv.__doc__ = "Straighten, native vector env: N aircraft in one batched plant." + _DOC
