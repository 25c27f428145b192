"""Regression: a loaded rolling spring whose pair crosses a periodic boundary (pair order swap).

The same two-sphere experiment as tests/test_plugin.py::test_rolling_spring_survives_periodic_swap,
run through LAMMPS 22Jul2025's own ``pair_style granular`` with ``rolling sds``. Its neighbor
history negates every stored value when a pair is found in the other order; the rolling
displacement must not be negated (v_roll = R (w_i - w_j) x n is symmetric under i <-> j), so the
spring flips and pumps energy. That is the unphysical kinetic-energy gain seen in sheared
packings with mu_r = 0.2. The test asserts the physics, so it is a strict xfail on this LAMMPS
version: if an upgrade fixes the bug it will XPASS and fail, telling us to drop the workaround
(engine: plugin is the default for rolling).
"""

import numpy as np
import pytest

from shearcal.core import material as mat
from shearcal.core.contact import epsd_as_sds
from test_plugin import DIAM, E_MOD, NU, RHO, _crossing_run

pytestmark = pytest.mark.lammps


def _native_crossing(tmp_path, vx, tag):
    m = mat.Material(E_MOD, NU, RHO, DIAM / 2, 0.9)
    sds = epsd_as_sds(m, 1.0, 5000.0, eta_r=0.0)
    pair = (
        "pair_style granular\n"
        f"pair_coeff * * hertz/material {E_MOD} 0.9 {NU} damping coeff_restitution "
        f"tangential linear_nohistory 0 0 rolling sds {sds.k_roll} 0.0 1.0"
    )
    rows, w0 = _crossing_run(tmp_path, None, vx, tag=tag, pair_lines=pair)
    return rows[:, 1:3], w0


@pytest.mark.xfail(strict=True, reason="LAMMPS 22Jul2025 rolling sds history is negated on pair-order swap")
def test_native_rolling_spring_survives_periodic_swap(tmp_path):
    ref, w0 = _native_crossing(tmp_path, 0.0, "ref")
    mov, _ = _native_crossing(tmp_path, 2.0, "mov")
    # at rest the spring is restoring: no energy is gained
    assert (ref**2).sum(axis=1).max() <= w0**2 * 1.05
    # moving across the boundary must not change the rotation (it does with the bug)
    assert np.abs(mov - ref).max() < 1e-6 * w0
