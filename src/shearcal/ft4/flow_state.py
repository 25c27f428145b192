"""Flow state of an FT4 run from its <U_theta>(rho, z) field (issue 13; paper section 5.3, A.2).

The paper's eq 32 and local mu* only mean something if the bed shears in a band under the blades
(H_gamma ~ 10 d_p, eq 29). Two failures give a torque but no shear band:

- ``rigid_rotation``: the bed co-rotates with the head (the paper's mu_w = 0.05 run, Table 8):
  <U_theta>/(Omega rho) near 1 just below the blades *and* deep below them.
- ``head_slip``: the head slides over a bed that does not shear: <U_theta> near 0 just below the
  blades.
- ``shear_band``: otherwise (the ok state).

Both tests use a co-rotation fraction of a z layer, sum U_theta / sum Omega rho over its cells
with rho_min < rho <= rho_max (a ratio of sums: no division by small rho near the axis, and the
noise of single cells averages out).

Default thresholds (returned with the result, for the run's attributes):

- near layer: the cells 2 to 5.5 d_p below the blades' lower edge. It starts 0.6 kernel cutoffs
  (cutoff = the cell, 3.2 d_p) below the blades, so that the material trapped between the blades,
  which co-rotates in every state, adds < 1 % there; it is one cell deep, so that a cell centre
  falls in it however the grid is aligned;
- far layer: the cells deeper than ``far_depth`` = 10 d_p below the blades, i.e. below the
  paper's shear-band height H_gamma; a shear band has died out there;
- ``slip_fraction`` = 0.1: a band whose velocity falls linearly over H_gamma (Bridgwater et al.,
  the paper's ref. 9), smoothed by the 3.2 d_p kernel, reads 0.51-0.74 in the near layer
  (depending on the grid's alignment), a slipping head 0.00 (plus its creep). A band of
  5 d_p reads 0.09-0.51: bands that thin are at the limit of what 3.2 d_p cells resolve, and
  the returned fractions show how close a run came;
- ``rigid_fraction`` = 0.8: a rigid bed moves at ~1 (less a little at the wall, where the cup
  drags); a shear band leaves the far layer at ~0; 0.8 keeps a margin for the wall and noise.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np
import xarray as xr

FlowStateName = Literal["shear_band", "rigid_rotation", "head_slip"]


@dataclass(frozen=True)
class FlowCriterion:
    """Thresholds of the classification (lengths in m, fractions of Omega rho)."""

    near_depth_min: float  # m, near layer: blade_bottom - near_depth_max <= z <= blade_bottom - near_depth_min
    near_depth_max: float  # m
    far_depth: float  # m, far layer: z <= blade_bottom - far_depth
    rigid_fraction: float = 0.8
    slip_fraction: float = 0.1
    rho_min: float = 0.0  # m
    rho_max: float = math.inf  # m

    @classmethod
    def for_particles(cls, particle_diameter: float, near_depth_dp: tuple[float, float] = (2.0, 5.5),
                      far_depth_dp: float = 10.0, **kwargs: float) -> FlowCriterion:
        """The defaults, depths in particle diameters of ``particle_diameter`` [m]."""
        return cls(near_depth_min=near_depth_dp[0] * particle_diameter, near_depth_max=near_depth_dp[1] * particle_diameter,
                   far_depth=far_depth_dp * particle_diameter, **kwargs)


@dataclass(frozen=True)
class FlowState:
    """Classified state with the measured co-rotation fractions and the criterion."""

    state: FlowStateName
    corotation_near: float  # 1, <U_theta>/(Omega rho) just below the blades
    corotation_far: float  # 1, below the shear-band height (NaN if the bed is not that deep)
    criterion: FlowCriterion
    reason: str

    @property
    def ok(self) -> bool:
        return self.state == "shear_band"

    def attrs(self) -> dict[str, float | str]:
        """Flat dict for the run's netCDF attributes (infinite bounds as strings)."""
        out: dict[str, float | str] = {"flow_state": self.state, "flow_state_reason": self.reason,
                                       "flow_corotation_near": self.corotation_near,
                                       "flow_corotation_far": self.corotation_far}
        for key, value in asdict(self.criterion).items():
            out[f"flow_criterion_{key}"] = value if math.isfinite(value) else str(value)
        return out


def corotation_fraction(velocity_theta: xr.DataArray, angular_velocity: float, z_min: float, z_max: float,
                        rho_min: float = 0.0, rho_max: float = math.inf) -> float:
    """sum U_theta / sum Omega rho over the cells with z_min <= z <= z_max [m] and
    rho_min < rho <= rho_max [m] of a (rho, z) field [m/s]; NaN if no cell."""
    rho, z = velocity_theta["rho"], velocity_theta["z"]
    cells = velocity_theta.where((z >= z_min) & (z <= z_max) & (rho > rho_min) & (rho <= rho_max))
    solid = cells.notnull()
    if not bool(solid.any()):
        return float("nan")
    return float(cells.sum() / (angular_velocity * rho.broadcast_like(cells).where(solid)).sum())


def classify_flow(velocity_theta: xr.DataArray, angular_velocity: float, blade_bottom: float,
                  criterion: FlowCriterion) -> FlowState:
    """State of a run from its time-averaged <U_theta>(rho, z) [m/s] (e.g.
    :func:`shearcal.ft4.coarse_grain.velocity_theta_field`), the head's Omega [rad/s] and the
    height of the blades' lower edge [m] (the bed lies below it)."""
    c = criterion
    near = corotation_fraction(velocity_theta, angular_velocity, blade_bottom - c.near_depth_max,
                               blade_bottom - c.near_depth_min, c.rho_min, c.rho_max)
    far = corotation_fraction(velocity_theta, angular_velocity, -math.inf, blade_bottom - c.far_depth,
                              c.rho_min, c.rho_max)
    if not np.isfinite(near):
        raise ValueError("no cell in the near layer below the blades: check blade_bottom and near_depth_*")
    state: FlowStateName
    if near < c.slip_fraction:
        state, reason = "head_slip", f"near-layer co-rotation {near:.3f} < slip_fraction {c.slip_fraction}"
    elif np.isfinite(far) and far >= c.rigid_fraction and near >= c.rigid_fraction:
        state, reason = "rigid_rotation", (f"co-rotation near {near:.3f} and far {far:.3f} >= rigid_fraction "
                                           f"{c.rigid_fraction}")
    else:
        state, reason = "shear_band", f"co-rotation near {near:.3f}, far {far:.3f}"
    return FlowState(state, near, far, c, reason)
