"""rft_model's reference for the FMU's coupling inputs and drive: the external-force law,
the per-pair law, Burrower.set_external_force and the sine drive, and their refusals."""
import math

import pytest

from rft_model import designs as D
from rft_model import halfstroke
from rft_model import locomotion as L


def test_external_force_law_holds_the_pair_until_the_force_is_reached():
    d = D.DESIGNS["45-FJ"]
    b = L.Burrower(d, law=halfstroke.PerPairLaw(d, 0.0, None, 50.0))     # rear: 50 N, far above the front's RFT force
    b.begin_half(+1)
    b.move_to(0.02)
    assert b.x_rear == 0.0 and b.x_front == pytest.approx(0.02)   # the rear does not move
    assert b.force_rear == 50.0 and b.theta_rear == d.theta_min_rad
    x_front, work = b.x_front, b.work
    b.set_external_force("rear", 0.5)                             # now below the front's: the rear takes the travel
    assert (b.x_front, b.x_rear, b.work) == (x_front, 0.0, work)  # the state carries over
    b.move_to(0.03)
    assert b.x_front == x_front and b.x_rear == pytest.approx(-0.01)
    assert b.force_rear == 0.5 and b.force == 0.5
    b.set_external_force("rear", -0.5)                            # |force| is used: no change, no reopening
    assert b.force_rear == 0.5


def test_refusals_name_what_is_wrong():
    d = D.DESIGNS["45-FJ"]
    with pytest.raises(ValueError, match="waveform must be one of triangle, sine, got 'square'"):
        L.burrow(d, 0.1, waveform="square")
    with pytest.raises(ValueError, match="give either law or front_force_N"):
        L.burrow(d, 0.1, law=halfstroke.PerPairLaw(d), front_force_N=1.0)
    b = L.Burrower(d, law=halfstroke.PerPairLaw(d, 0.0, None, 3.0))
    with pytest.raises(ValueError, match="the front pair has no external force"):
        b.set_external_force("front", 1.0)


def test_sine_drive():
    assert L.extension_at("sine", 0.1, +1, 0.5) == pytest.approx(0.05)
    assert L.extension_at("sine", 0.1, -1, 0.0) == pytest.approx(0.1)
    assert L.extension_at("triangle", 0.1, -1, 0.25) == pytest.approx(0.075)
    r = L.burrow(D.DESIGNS["30-FJ"], 0.1, 6.0, n_cycles=2, samples_per_half=4, waveform="sine")
    assert r.waveform == "sine"
    assert r.actuator_extension_m[1] == pytest.approx(0.1 * (1 - math.cos(math.pi / 4)) / 2)
    assert list(r.cycle_count) == [0] * 8 + [1] * 8 + [2]
    assert math.isnan(r.last_cycle_translation_ratio[0])
    assert r.last_cycle_translation_ratio[-1] == r.translation_ratio
