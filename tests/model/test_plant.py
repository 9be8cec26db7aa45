"""heliman_env/model/plant.py: the batch API's own argument checks (step size, env count, castor mode), each a
ParameterError naming the argument."""

from __future__ import annotations

import pytest

from heliman_env.model import ParameterError, Plant


def test_plant_argument_errors_are_parameter_errors(aircraft, deck):
    with pytest.raises(ParameterError, match=r"dt=0\.5"):
        Plant(aircraft, deck, dt=0.5)
    with pytest.raises(ParameterError, match="num_envs"):
        Plant(aircraft, deck, num_envs=0)
    plant = Plant(aircraft, deck)
    with pytest.raises(ParameterError, match="castor_mode=2"):
        plant.reset(castor_mode=2)
