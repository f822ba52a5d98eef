"""Metrics of the harness on synthetic curves (fixtures made here, named synthetic: not measurements)."""
import math

import numpy as np
import pytest

from validation.analysis.compare import (
    align,
    error_metrics,
    first_crossing,
    mobilisation_length,
    reversal_discrepancy,
)


def test_align_on_the_overlap_and_error_is_S_minus_D():
    x = np.linspace(0, 100, 51)
    synthetic_ref = np.sin(x / 20)
    a = align(x[5:], synthetic_ref[5:] + 0.1, x, synthetic_ref, n=101)
    assert a.x.iloc[0] == pytest.approx(10.0) and a.x.iloc[-1] == pytest.approx(100.0)
    assert np.allclose(a.E, 0.1, atol=2e-3)
    m = error_metrics(a)
    assert m["mean_E"] == pytest.approx(0.1, abs=2e-3)


def test_curves_that_do_not_overlap_are_refused():
    with pytest.raises(ValueError, match="do not overlap"):
        align([0, 1], [0, 1], [2, 3], [0, 1])


def test_first_crossing_interpolates():
    assert first_crossing([0, 10, 20], [0, 10, 20], 15) == pytest.approx(15)
    assert math.isnan(first_crossing([0, 1], [0, 1], 5))
    assert first_crossing([0, 10], [10, 0], 2.5, rising=False) == pytest.approx(7.5)


def test_mobilisation_length_of_a_synthetic_exponential_rise():
    d_m = 8.0
    x = np.linspace(0, 100, 2001)
    synthetic_force = np.where(x < 40, 5.0, -3.0 * (1 - np.exp(-(x - 40) / d_m)))
    L = mobilisation_length(x, synthetic_force, 40.0)
    assert L == pytest.approx(d_m * math.log(20), rel=2e-2)  # 95 % of an exponential: 3 d_m (tail mean is a hair below 3)


def test_reversal_discrepancy_separates_the_window():
    x = np.linspace(0, 100, 1001)
    synthetic_ref = np.ones_like(x)
    sim = synthetic_ref + np.where((x >= 50) & (x <= 70), 2.0, 0.0)
    r = reversal_discrepancy(align(x, sim, x, synthetic_ref, n=1001), 50.0)
    assert r["E_at_reversal"] == pytest.approx(2.0) and r["mean_abs_E_after_window"] < 0.05


def test_ramp_fit_recovers_the_mobilisation_length_of_synthetic_data():
    from validation.analysis.compare import fit_ramp_mobilisation
    x = np.linspace(0, 100, 801)
    synthetic_force = np.where(x < 30, 4.0, -2.0 * np.minimum(1.0, (x - 30) / 12.0))
    fit = fit_ramp_mobilisation(x, synthetic_force + 0.01 * np.sin(7 * x), 30.0)
    assert fit["d_m"] == pytest.approx(12.0, rel=0.03) and fit["F_ss"] == pytest.approx(2.0, rel=0.01)
