"""The exception tree: input faults are ValueErrors too, everything is a CybercarError."""

import pytest

import cybercar


@pytest.mark.parametrize(
    "cls", [cybercar.PlanError, cybercar.ScenarioError, cybercar.ConfigError]
)
def test_input_errors_are_value_errors(cls: type) -> None:
    assert issubclass(cls, cybercar.CybercarError)
    assert issubclass(cls, ValueError)
    assert cls.__module__ == "cybercar"


def test_simulation_error_is_not_a_value_error() -> None:
    assert issubclass(cybercar.SimulationError, cybercar.CybercarError)
    assert not issubclass(cybercar.SimulationError, ValueError)
