import pytest

from sma_beam_model.catalog import LoadedScenario, load_scenario
from sma_mpc_controller.config import MpcConfig


@pytest.fixture(scope="session")
def simulation() -> LoadedScenario:
    return load_scenario("paper-simulation")


@pytest.fixture(scope="session")
def experiment() -> LoadedScenario:
    return load_scenario("paper-experiment")


def config_of(loaded: LoadedScenario, **kwargs) -> MpcConfig:
    return MpcConfig(loaded.scenario, loaded.models, **kwargs)
