import numpy as np
import pytest

from sma_beam_model.catalog import load_model
from sma_beam_model.model_file import BeamModels


@pytest.fixture(scope="session")
def paper() -> BeamModels:
    return load_model("paper-eq29")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(29)
