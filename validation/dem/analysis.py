"""Figures read off a foot run's table (Kim et al. 2023, Sec. 4.2): opening and closing distances, the
closed angle, the sign change of the force and its mobilisation length at the loading reversal.

They live in validation.compare, the harness's one definition of each; re-exported here for the DEM side.
"""
from validation.compare import (closed_angle_deg, closing_distance_mm, first_crossing_mm, mean_theta_deg,  # noqa: F401
                                opening_distance_mm, reversal_figures, smooth, steady_force)

__all__ = ["mean_theta_deg", "smooth", "first_crossing_mm", "opening_distance_mm", "closed_angle_deg",
           "closing_distance_mm", "reversal_figures", "steady_force"]
