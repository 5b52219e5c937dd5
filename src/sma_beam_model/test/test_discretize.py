"""ZOH discretisation against an independent implementation, scipy.signal.cont2discrete, and the
analytic solution of the thermal model."""

import numpy as np
import pytest
from scipy.signal import cont2discrete

from sma_beam_model.deformation import BeamParameters, deformation_model
from sma_beam_model.discretize import at_sample_time, zoh
from sma_beam_model.errors import ConfigError
from sma_beam_model.statespace import StateSpace


def scipy_signal_zoh(model: StateSpace, ts: float) -> tuple[np.ndarray, np.ndarray]:
    d = np.zeros((model.C.shape[0], model.n_inputs))
    a, b, _, _, _ = cont2discrete((model.A, model.B, model.C, d), ts, method="zoh")
    return a, b


@pytest.mark.parametrize("ts", [0.001, 0.01])
@pytest.mark.parametrize("part", ["deformation", "thermal"])
def test_zoh_matches_scipy_signal(paper, part, ts):
    model = getattr(paper, part)
    discrete = zoh(model, ts)
    a_ref, b_ref = scipy_signal_zoh(model, ts)
    np.testing.assert_allclose(discrete.A, a_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(discrete.B, b_ref, rtol=1e-10, atol=1e-18)
    np.testing.assert_array_equal(discrete.C, model.C)
    assert discrete.sample_time_s == ts


def test_zoh_of_a_model_from_physical_parameters_matches_scipy_signal():
    model = deformation_model(BeamParameters(mass_kg=0.35, damping_n_s_m=0.1, stiffness_n_m=900.0,
                                             force_per_volt_n_v=3e-4))
    discrete = zoh(model, 0.002)
    a_ref, b_ref = scipy_signal_zoh(model, 0.002)
    np.testing.assert_allclose(discrete.A, a_ref, rtol=1e-12)
    np.testing.assert_allclose(discrete.B, b_ref, rtol=1e-10)


def test_thermal_zoh_has_the_analytic_first_order_solution(paper):
    # P integrates u exactly; T follows dT/dt = a P - c T: for P held at 1 W and T(0) = 0,
    # T(ts) = (a/c) (1 - exp(-c ts)).
    ts = 0.01
    discrete = zoh(paper.thermal, ts)
    a, c = paper.thermal.A[1, 0], -paper.thermal.A[1, 1]
    assert discrete.A[0, 0] == pytest.approx(1.0)
    assert discrete.B[0, 0] == pytest.approx(paper.thermal.B[0, 0] * ts)
    assert discrete.A[1, 0] == pytest.approx(a / c * (1 - np.exp(-c * ts)), rel=1e-12)


@pytest.mark.parametrize("ts", [0.0, -0.01, float("nan"), float("inf")])
def test_zoh_refuses_a_non_positive_or_non_finite_sample_time(paper, ts):
    with pytest.raises(ConfigError) as error:
        zoh(paper.deformation, ts)
    assert error.value.field == "sample_time_s"


def test_a_discrete_model_is_used_only_at_its_own_sample_time(paper):
    discrete = zoh(paper.deformation, 0.01)
    assert at_sample_time(discrete, 0.01, "deformation") is discrete
    with pytest.raises(ConfigError, match=r"discrete at 0\.01 s but the sample time is 0\.001 s"):
        at_sample_time(discrete, 0.001, "deformation")
