import pytest

from sma_beam_model.catalog import LoadedScenario, load_scenario


@pytest.fixture(scope="session")
def simulation() -> LoadedScenario:
    return load_scenario("paper-simulation")


@pytest.fixture(scope="session")
def experiment() -> LoadedScenario:
    return load_scenario("paper-experiment")
