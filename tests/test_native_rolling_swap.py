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

from shearcal import material as mat
from shearcal.contact import epsd_as_sds
from test_plugin import DIAM, E_MOD, HEADER, NU, RHO, run_lmp

pytestmark = pytest.mark.lammps


def _native_crossing(tmp_path, vx, tag):
    w0, delta = 10.0, 2e-6
    x = (DIAM - delta) / 2.0
    m = mat.Material(E_MOD, NU, RHO, DIAM / 2, 0.9)
    sds = epsd_as_sds(m, 1.0, 5000.0, eta_r=0.0)
    script = HEADER + f"""
boundary p p p
region box block -0.001 0.001 -0.001 0.001 -0.001 0.001
create_box 1 box
create_atoms 1 single {-x} 0 0
create_atoms 1 single {x} 0 0
set type 1 diameter {DIAM} density {RHO}
velocity all set {vx} 0 0
set atom 1 omega 0 0 {w0}
pair_style granular
pair_coeff * * hertz/material {E_MOD} 0.9 {NU} damping coeff_restitution tangential linear_nohistory 0 0 rolling sds {sds.k_roll} 0.0 1.0
neighbor 0.0001 bin
neigh_modify delay 0 every 1 check yes
atom_modify sort 10 0.0005
fix 1 all nve/sphere
fix 2 all setforce 0 0 0
dump d all custom 10 w_{tag}.dump id x omegaz
dump_modify d sort id format float %.17g
timestep 1e-6
thermo 100000
run 3000
"""
    run_lmp(tmp_path, script, name=f"in.{tag}")
    rows = []
    lines = (tmp_path / f"w_{tag}.dump").read_text().splitlines()
    for k, line in enumerate(lines):
        if line.startswith("ITEM: TIMESTEP"):
            rows.append([float(lines[k + 9].split()[2]), float(lines[k + 10].split()[2])])
    return np.array(rows), w0


@pytest.mark.xfail(strict=True, reason="LAMMPS 22Jul2025 rolling sds history is negated on pair-order swap")
def test_native_rolling_spring_survives_periodic_swap(tmp_path):
    ref, w0 = _native_crossing(tmp_path, 0.0, "ref")
    mov, _ = _native_crossing(tmp_path, 2.0, "mov")
    # at rest the spring is restoring: no energy is gained
    assert (ref**2).sum(axis=1).max() <= w0**2 * 1.05
    # moving across the boundary must not change the rotation (it does with the bug)
    assert np.abs(mov - ref).max() < 1e-6 * w0
