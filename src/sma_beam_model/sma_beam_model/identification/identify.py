"""The identification procedure of Sect. 4.1, from a Recording to validated models.

1. the free second-order deformation model by subspace identification (PO-MOESP) at the recorded rate;
2. the check that the input excites the band around the resonance it found;
3. the structured deformation model (eq. 2) by prediction-error minimisation, started from (1);
4. the thermal model: eq. 5 (the paper's structure, started from an equation-error estimate) or
   Joule heating per wire (`joule_fit`), as asked; by default both, and the one whose temperature
   fits the validation blocks better is kept (a structure the data cannot fit at all is out);
5. every model's fit on the validation blocks, and warnings for what looks doubtful.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.signal import welch

from ..errors import DataError
from ..scenario import ThermalKind
from ..statespace import StateSpace
from . import PAPER_SAMPLE_TIME_S
from .joule_fit import JouleFit, fit_joule
from .recording import DEFLECTION, TEMPERATURE, VOLTAGE, Recording
from .structured import ModelFit, fit_deformation, fit_free_deformation, fit_thermal
from .subspace import continuous_equivalent, in_output_basis, po_moesp
from .validation import FitGrid, fit_percent

EXCITED_FRACTION = 1e-2  # the excited band: where the input's spectrum is above this fraction of its peak
DOUBTFUL_FIT_PERCENT = 80.0
DOUBTFUL_RELATIVE_ERROR = 0.1


class Structure(enum.Enum):
    PAPER = "paper"  # eq. 2 and eq. 5, in eq. 29's state basis
    FREE = "free"  # the free deformation model, with the structured thermal model
    BOTH = "both"


AUTO = "auto"  # the thermal structure: both fitted, the better kept


@dataclass(frozen=True)
class Identification:
    recording: Recording
    grid: FitGrid
    deformation: ModelFit
    free_deformation: ModelFit
    thermal: ModelFit
    thermal_kind: ThermalKind  # which structure `thermal` has: eq. 5's or Joule heating
    thermal_candidates: dict[str, float | str]  # each structure tried: its validation temperature fit, or why not
    joule: JouleFit | None  # the Joule fit's per-wire figures, when it is the one kept
    excited_band_hz: tuple[float, float]
    validation_fit_percent: dict[str, float]
    estimation_fit_percent: dict[str, float]
    warnings: list[str]


def identify(recording: Recording, sample_time_s: float | None = PAPER_SAMPLE_TIME_S,
             progress: Callable[[str], None] = lambda _: None,
             thermal_kind: ThermalKind | str = AUTO) -> Identification:
    grid = FitGrid.of(recording.sample_time_s, recording.samples, sample_time_s)
    progress(f"free deformation model by subspace identification ({recording.samples} samples)")
    a, c = _subspace_model(recording, grid)
    poles = np.linalg.eigvals(a)
    band = _excited_band(recording)
    resonance = float(np.max(np.abs(np.log(poles.astype(complex)))) / (2 * np.pi * recording.sample_time_s))
    if not band[0] <= resonance <= band[1]:
        raise DataError(VOLTAGE, f"does not excite the beam's resonance: its spectrum covers {band[0]:.3g} to "
                        f"{band[1]:.3g} Hz, the resonance found is at {resonance:.3g} Hz")
    if not np.all(np.abs(poles) < 1):
        raise DataError(DEFLECTION, "follows no stable second-order model of the voltage (subspace poles "
                        f"{', '.join(f'{p:.4g}' for p in poles)})")
    free_discrete, free_fit = fit_free_deformation(recording, grid,
                                                   StateSpace(a, np.zeros((2, 1)), c, recording.sample_time_s))
    free_continuous = in_output_basis(continuous_equivalent(free_discrete))
    progress("structured deformation model (eq. 2) by prediction-error minimisation")
    start = (float(np.linalg.det(free_continuous.A)), max(-float(np.trace(free_continuous.A)), 1e-3))
    deformation = fit_deformation(recording, grid, start)
    kind, thermal, joule, candidates = _thermal(recording, grid, thermal_kind, progress)
    free_fit = ModelFit(free_continuous, free_fit.parameters, free_fit.measured, free_fit.simulated)
    validation = grid.resampled_validation
    fits = {mask_name: _fits(deformation, free_fit, thermal, mask)
            for mask_name, mask in (("validation", validation), ("estimation", ~validation))}
    return Identification(recording, grid, deformation, free_fit, thermal, kind, candidates, joule, band,
                          fits["validation"], fits["estimation"], _warnings(deformation, thermal, fits["validation"]))


def _thermal(recording: Recording, grid: FitGrid, asked: ThermalKind | str, progress: Callable[[str], None]
             ) -> tuple[ThermalKind, ModelFit, JouleFit | None, dict[str, float | str]]:
    """The thermal model of the structure asked for, or of both the one that fits the validation
    temperature better; with what each structure tried gave."""
    kinds = list(ThermalKind) if asked == AUTO else [ThermalKind(asked)]
    fitted: dict[ThermalKind, tuple[ModelFit, JouleFit | None]] = {}
    candidates: dict[str, float | str] = {}
    validation = grid.resampled_validation
    for kind in kinds:
        try:
            if kind is ThermalKind.JOULE:
                progress("Joule thermal model (each wire u^2/R, the sensor reading the hotter) by "
                         "prediction-error minimisation")
                joule = fit_joule(recording, grid)
                fitted[kind] = (joule.shared, joule)
            else:
                progress("structured thermal model (eq. 5) by prediction-error minimisation")
                fitted[kind] = (fit_thermal(recording, grid), None)
        except DataError as error:
            if len(kinds) == 1:
                raise
            candidates[kind.value] = str(error)
            continue
        fit = fitted[kind][0]
        candidates[kind.value] = fit_percent(fit.measured[1, validation], fit.simulated[1, validation])
    if not fitted:
        raise DataError(TEMPERATURE, f"fits no thermal structure: {'; '.join(map(str, candidates.values()))}")
    kind = max(fitted, key=lambda k: float(candidates[k.value]))
    return kind, *fitted[kind], candidates


def _subspace_model(recording: Recording, grid: FitGrid) -> tuple[np.ndarray, np.ndarray]:
    """A and C of PO-MOESP on the fit blocks."""
    fitted = ~grid.validation(recording.times_s)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], fitted.astype(np.int8), [0]])))
    segments = [(recording.voltage_v[a:b], recording.deflection_m[a:b]) for a, b in zip(edges[::2], edges[1::2],
                                                                                         strict=True)]
    a, c, _ = po_moesp(segments, order=2)
    return a, c


def _excited_band(recording: Recording) -> tuple[float, float]:
    frequencies, density = welch(recording.voltage_v, fs=1 / recording.sample_time_s,
                                 nperseg=min(recording.samples, 8192))
    excited = frequencies[density >= EXCITED_FRACTION * density.max()]
    return float(excited.min()), float(excited.max())


def _fits(deformation: ModelFit, free: ModelFit, thermal: ModelFit, mask: np.ndarray) -> dict[str, float]:
    return {
        "deflection_paper": fit_percent(deformation.measured[0, mask], deformation.simulated[0, mask]),
        "deflection_free": fit_percent(free.measured[0, mask], free.simulated[0, mask]),
        "power": fit_percent(thermal.measured[0, mask], thermal.simulated[0, mask]),
        "temperature": fit_percent(thermal.measured[1, mask], thermal.simulated[1, mask]),
    }


def _warnings(deformation: ModelFit, thermal: ModelFit, fits: dict[str, float]) -> list[str]:
    warnings = [f"{name}: validation fit {value:.1f} % is below {DOUBTFUL_FIT_PERCENT:g} %"
                for name, value in fits.items() if not value >= DOUBTFUL_FIT_PERCENT]
    for fit in (deformation, thermal):
        warnings += [f"{name}: standard error {e.standard_error:.3g} is over {DOUBTFUL_RELATIVE_ERROR:.0%} of "
                     f"its value {e.value:.4g}" for name, e in fit.parameters.items()
                     if not abs(e.standard_error) <= DOUBTFUL_RELATIVE_ERROR * abs(e.value)]
    return warnings


def check_fit(identification: Identification, minimum_percent: float, structure: Structure) -> None:
    """DataError when a model that would be written fits the validation data worse than `minimum_percent`."""
    names = ["power", "temperature"]
    names += ["deflection_paper"] if structure is not Structure.FREE else []
    names += ["deflection_free"] if structure is not Structure.PAPER else []
    for name in names:
        value = identification.validation_fit_percent[name]
        if not value >= minimum_percent:
            raise DataError(name, f"validation fit {value:.1f} % is below the minimum {minimum_percent:g} %: "
                            "these data do not determine the model")
