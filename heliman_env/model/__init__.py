"""The HeliMan plant (Linn and Langlois 2006): parameters, sub-models, equations of motion, integrator.

Modules mirror the paper's section II.A: `tire` (3), `castor` (2), `probe` (4), `aero` (5), `dynamics` (1),
`integrator` (II.C), plus `deck_motion` (beyond the paper), `params` (files) and `plant` (the batch).
"""

from .params import Aircraft, Deck, ParameterError, load_aircraft, load_deck
from .plant import DEFAULT_DT, DT_RANGE, INTEGRATORS, Plant, PlantSnapshot
from .tire import SmileyHorneTire

__all__ = [
    "DEFAULT_DT",
    "DT_RANGE",
    "INTEGRATORS",
    "Aircraft",
    "Deck",
    "ParameterError",
    "Plant",
    "PlantSnapshot",
    "SmileyHorneTire",
    "load_aircraft",
    "load_deck",
]
