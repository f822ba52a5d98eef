"""Granular media and the RFT coefficient functions (paper Sec. 3.3.1).

* alpha_x, alpha_z: Li, Zhang, Goldman, Science 339:1408 (2013), generic 2D RFT stress per unit depth,
  times the medium's scaling factor zeta.
* f_1, f_23: Treers, Cao, Stuart, IEEE RA-L 6(2):1887 (2021), normalised horizontal plate force along the
  plate (f_1, of the tangential speed v_t) and along its normal (f_23, of the normal speed v_n); the
  coefficients are those published with the authors' code (granular_rft_3D, rft_3D_body.m).

Angle convention of this project (the paper's footnote 1 trap, see ``forces``): theta is the angle
between a plate and the direction of travel; a plate moving at unit speed has v_t = cos(theta) and
v_n = sin(theta).  The paper's formulas are written in Treers et al.'s psi = theta + pi/2.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Li et al. 2013, generic coefficients, N/cm^3 (stress per cm of depth) -> SI N/m^3 below.
LI2013_COEFFS_N_PER_CM3 = {
    "A00": 0.206, "A10": 0.169, "B11": 0.212, "B01": 0.358, "B-11": 0.055,
    "C11": -0.124, "C01": 0.253, "C-11": 0.007, "D10": 0.088,
}
_N_PER_CM3_TO_N_PER_M3 = 1.0e6

# Treers et al. 2021, published with their code (rft_3D_body.m).
TREERS2021_A = (0.440850096954369, 3.62263982880971, 1.60910808139526, 0.832324700111401)
TREERS2021_B = (1.99392673405210, 1.61146827229181, 0.973746396532650, 5.81083560370960)
#: |F~1| / |F~23| = A4 / B4 (Treers et al. 2021), the ratio in the paper's F^_1.
F1_OVER_F23 = TREERS2021_A[3] / TREERS2021_B[3]


def alpha_z(beta, gamma, zeta=1.0):
    """Vertical RFT stress per unit depth, N/m^3 (Li et al. 2013)."""
    c = LI2013_COEFFS_N_PER_CM3
    a = (c["A00"] + c["A10"] * np.cos(2 * beta) + c["B11"] * np.sin(2 * beta + gamma)
         + c["B01"] * np.sin(gamma) + c["B-11"] * np.sin(-2 * beta + gamma))
    return zeta * a * _N_PER_CM3_TO_N_PER_M3


def alpha_x(beta, gamma, zeta=1.0):
    """Horizontal RFT stress per unit depth, N/m^3 (Li et al. 2013).

    A vertical plate moving horizontally, alpha_x(pi/2, 0), gives 0.370 zeta N/cm^3: the paper's alpha_x.
    """
    c = LI2013_COEFFS_N_PER_CM3
    a = (c["C11"] * np.cos(2 * beta + gamma) + c["C01"] * np.cos(gamma)
         + c["C-11"] * np.cos(-2 * beta + gamma) + c["D10"] * np.sin(2 * beta))
    return zeta * a * _N_PER_CM3_TO_N_PER_M3


def f_1(v_t):
    """Normalised force along the plate, of the tangential unit speed v_t in [0, 1] (Treers et al. 2021)."""
    a1, a2, a3, a4 = TREERS2021_A
    v = np.clip(v_t, 0.0, 1.0)
    return a1 * (np.tanh(a2 * v - a3) + np.tanh(a3)) / a4


def f_23(v_n):
    """Normalised force along the plate normal, of the normal unit speed v_n in [0, 1] (Treers et al. 2021).

    v_n is clamped to [0, 1] so that atanh's argument B2 v_n - B3 stays inside [-0.974, 0.638].
    """
    b1, b2, b3, b4 = TREERS2021_B
    v = np.clip(v_n, 0.0, 1.0)
    return b1 * (np.arctanh(b2 * v - b3) + np.arctanh(b3)) / b4


@dataclass(frozen=True)
class Medium:
    """A granular medium as RFT sees it: the scaling factor zeta of Li et al.'s generic coefficients."""

    name: str
    zeta: float
    zeta_source: str

    def __post_init__(self):
        if not (np.isfinite(self.zeta) and 0.0 < self.zeta <= 10.0):
            raise ValueError(f"medium zeta must be in (0, 10], got {self.zeta!r}")

    @property
    def alpha_x_N_per_m3(self) -> float:
        """alpha_x for a vertical plate translated horizontally (paper Eq. 2-5), N/m^3."""
        return float(alpha_x(np.pi / 2, 0.0, self.zeta))


GLASS_BEADS = Medium(
    name="glass beads",
    zeta=0.33,
    zeta_source="Treers et al. 2021 (granular_rft_3D README): RFT scaling for their glass beads",
)
