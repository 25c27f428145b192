"""The smoke profile's two-value mu_w study end to end through Snakemake (issue 13): mu_w = 0
rotates the tiny cell's bed rigidly (named so, no mu*), mu_w = 0.3 shears it; both loadings."""

import subprocess

import numpy as np
import pytest
import xarray as xr

from test_workflow import SNAKEMAKE, copy_workflow, dry_run, planned_jobs

pytestmark = pytest.mark.lammps


@pytest.fixture(scope="module")
def wall_tree(tmp_path_factory):
    """The smoke study alone: the calibration's slope left out (the full smoke DAG, test_workflow,
    runs it with the calibration), so that only the four tiny FT4 runs and the table run."""
    root = copy_workflow(tmp_path_factory.mktemp("wall"))
    (root / "config" / "wall_only.yaml").write_text("wall_friction:\n  calibration_sensitivity: false\n")
    out = subprocess.run([*SNAKEMAKE, "--cores", "2", "wall_friction", "--configfile", "config/smoke.yaml",
                          "config/wall_only.yaml"], cwd=root, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-4000:]
    return root


def test_smoke_wall_friction_study_end_to_end(wall_tree):
    out = wall_tree / "results/smoke/wall_friction"
    ds = xr.open_dataset(out / "table8.nc")
    assert list(ds["mu_w"].values) == [0.0, 0.3]
    assert list(ds["loading"].values) == ["paper", "instrument"]
    # mu_w = 0: the bed co-rotates with the head in both schemes: named, with its numbers, no mu*
    assert list(ds["status"].values) == ["rigid_rotation", "ok"]
    assert list(ds["run_status"].sel(mu_w=0.0).values) == ["rigid_rotation", "rigid_rotation"]
    assert np.isnan(ds["mu_star_local"].sel(mu_w=0.0)).all() and np.isnan(ds["mu_star_torque"].sel(mu_w=0.0)).all()
    assert (ds["flow_corotation_far"].sel(mu_w=0.0) >= ds["rigid_fraction"].sel(mu_w=0.0)).all()
    # mu_w = 0.3 shears: a finite local mu* of a frictional bed in both schemes
    ok = ds["mu_star_local"].sel(mu_w=0.3).values
    assert np.isfinite(ok).all() and (0.1 < ok).all() and (ok < 1.0).all()
    assert float(ds["mu_star"].sel(mu_w=0.3)) == float(ds["mu_star_local"].sel(mu_w=0.3, loading="paper"))
    assert np.isfinite(ds["shear_zone_stress_ratio"].values).all()
    # the paper's 3.2 d_p cell is taller than the smoke's 2 d_p shear zone: no number, and why
    assert ds.attrs["paper_cell_dp"] == 3.2
    assert np.isnan(ds["mu_star_local_paper_cell"]).all()
    assert list(ds["mu_star_local_paper_cell_status"].sel(mu_w=0.0).values) == ["run rigid_rotation"] * 2
    assert all(s.startswith("no cell centre in the shear zone") for s in ds["mu_star_local_paper_cell_status"].sel(mu_w=0.3).values)
    md = (out / "table8.md").read_text()
    assert "**rigid_rotation**" in md and "rigid_fraction" in md
    assert (out / "figure13.png").stat().st_size > 0
    # the paper-loaded runs are ft4.runs' own (one directory each), the instrument's two more
    assert len(list((wall_tree / "results/smoke/ft4").glob("*/run.nc"))) == 4


def test_smoke_wall_friction_rerun_does_nothing(wall_tree):
    text = dry_run(wall_tree, "wall_friction", "--configfile", "config/smoke.yaml", "config/wall_only.yaml")
    assert planned_jobs(text) == {}, text[-2000:]
