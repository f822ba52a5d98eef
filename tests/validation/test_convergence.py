"""Observed order and GCI (validation.analysis.convergence) on sequences whose answer is known exactly."""
import pytest

from validation.analysis.convergence import convergence


@pytest.mark.parametrize("order", [1.0, 2.0, 3.3])
def test_observed_order_of_an_exact_power_law_with_a_varying_ratio(order):
    h = (3.0, 4.0, 6.0)                        # r21 = 1.333, r32 = 1.5: not constant
    f = tuple(10.0 + 0.7 * x ** order for x in h)
    c = convergence(h, f)
    assert c["trend"] == "monotone"
    assert c["observed_order"] == pytest.approx(order, rel=1e-9)
    assert c["extrapolated"] == pytest.approx(10.0, rel=1e-9)
    # GCI_fine bounds the fine value's error with the safety factor 1.25
    assert c["gci_fine_abs"] == pytest.approx(1.25 * abs(f[0] - 10.0), rel=1e-9)


def test_oscillatory_and_flat_sequences_get_no_order():
    assert convergence((1, 2, 3), (1.0, 2.0, 1.5))["trend"] == "oscillatory"
    assert convergence((1, 2, 3), (1.0, 2.0, 1.5))["observed_order"] is None
    assert convergence((1, 2, 3), (1.0, 1.0, 1.5))["trend"] == "flat"


def test_bad_sizes_are_refused():
    with pytest.raises(ValueError, match="fine < medium < coarse"):
        convergence((2, 1, 3), (1, 2, 3))
