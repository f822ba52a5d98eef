"""Reduced-order granular Resistive Force Theory (RFT) model of the origami foot and burrower.

Kim, Treers, Huh, Stuart, "Efficient reciprocating burrowing with anisotropic origami feet",
Front. Robot. AI 10:1214160 (2023), Section 3.3.1, Eq. 2-5; and a quasi-static free-locomotion
model built on it (the paper's future work, Section 5).

SI units inside (m, rad, N, J); units in the names at the edges (``stroke_mm``, ``theta_deg``).
"""
from .designs import DESIGNS, FootDesign, design
from .forces import StageForces
from .kinematics import FootKinematics, fit_closing, fit_opening
from .locomotion import BurrowResult, burrow
from .media import GLASS_BEADS, Medium, alpha_x, alpha_z, f_1, f_23

__all__ = [
    "Medium", "GLASS_BEADS", "alpha_x", "alpha_z", "f_1", "f_23",
    "FootDesign", "DESIGNS", "design",
    "FootKinematics", "fit_opening", "fit_closing",
    "StageForces", "BurrowResult", "burrow",
]
