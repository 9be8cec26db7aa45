"""`heliman validate`: the paper's six full-scale validation cases (Linn and Langlois 2006, section III.C)
and a verification table of hand calculations against the model (section III.A).

Each case is run from its scenario file (`cases`), the behaviour the paper describes is checked on the run
(`checks`, each check labelled with what it tests: model behaviour, a hand figure, the model's own
consistency or a property of the inputs), the verification table sets independent hand calculations
(`hand`) next to the model's values (`verification`), and the outputs are written (`report`): the run
folder always, the docs page (validation.md from the templates in docs/templates/validation, and its
figures) only with --docs DIR. The paper publishes no measured data, so nothing is compared with experiment.
"""

from __future__ import annotations

from .cases import CASE2_VARIANTS, CASES, SHORT_FRACTION, TITLES, CaseResult, load_case, load_variant, validation_folder
from .run import run_case, run_validate, run_validate_cli

__all__ = [
    "CASE2_VARIANTS",
    "CASES",
    "SHORT_FRACTION",
    "TITLES",
    "CaseResult",
    "load_case",
    "load_variant",
    "run_case",
    "run_validate",
    "run_validate_cli",
    "validation_folder",
]
