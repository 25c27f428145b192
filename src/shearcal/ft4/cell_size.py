"""The local method's coarse-graining cell-size study (paper section 5.3: cells of 7, 5.1, 3.9
and 3.2 d_p, converged at 3.2 d_p in a cup of R_e = 50 d_p).

Every size re-reads the same snapshots of a run (no new simulation), so the sizes differ only
in the coarse-graining: the differences between them are resolution, not noise. What a cell
size resolves is set by the cell against the cup, not against the particle: the paper's 3.2 d_p
is 0.064 R_e, and in a scaled cup the ring that straddles the blades' root R_i (where the shear
stress falls to the core's) can weigh as much as a ring of the shear zone in the radial mean.

``cell_size.nc``: dimensions ``pair`` (Table 6's runs) and ``cell_size_dp``; the local mu*
(tau/P_local, Table 6's third column, and tau/sigma_zz), its SE, the cells actually used
(sizes are adjusted to fit R_e and the bed height) and each size's status: a size whose cells
have no centre in the shear zone is recorded as such, never as a number.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
import yaml  # noqa: E402

from shearcal.core import atomic  # noqa: E402
from shearcal.core.provenance import provenance_attrs  # noqa: E402
from shearcal.ft4 import analysis  # noqa: E402
from shearcal.ft4.coarse_grain import radial_average  # noqa: E402
from shearcal.ft4.geometry import CellGeometry  # noqa: E402
from shearcal.ft4.setup import ft4_setup  # noqa: E402

OK = "ok"
NO_CELL_IN_BAND = "no cell centre in the shear zone"


def local_method_by_cell_size(g: CellGeometry, omega: float, z_band: tuple[float, float], base_z: float,
                              snapshots: list, cell_sizes_dp: Sequence[float]) -> xr.Dataset:
    """The local method of one run's snapshots at each cell size [d_p] (dimension ``cell_size_dp``)."""
    rows = []
    for size in cell_sizes_dp:
        try:
            _, fields, profiles, local = analysis.local_method(g, omega, z_band, base_z, snapshots, size * g.diameter)
        except ValueError:  # slabs taller than the band: no centre in it
            rows.append({"status": f"{NO_CELL_IN_BAND} ({(z_band[1] - z_band[0]) / g.diameter:.3g} d_p tall)"})
            continue
        z = fields["z"].values
        rows.append({
            "status": OK, "mu": local.mu_star, "sem": local.mu_star_sem,
            "zz": radial_average(profiles["local_friction_zz"], g.blade_root_radius, g.cup_radius),
            "radial_cell_dp": float(fields.attrs["radial_cell_size_m"]) / g.diameter,
            "axial_cell_dp": float(fields.attrs["axial_cell_size_m"]) / g.diameter,
            "rings": int(fields.sizes["rho"]),
            "band_slabs": int(((z >= z_band[0]) & (z <= z_band[1])).sum()),
            "rho": profiles["rho"].values, "profile": profiles["local_friction"].values,
        })
    n_ring = max([len(r["rho"]) for r in rows if r["status"] == OK] or [1])

    def col(key, units, long_name, dtype=float):
        fill = math.nan if dtype is float else -1
        return ("cell_size_dp", np.array([r.get(key, fill) for r in rows], dtype=dtype),
                {"units": units, "long_name": long_name})

    def padded(key):
        out = np.full((len(rows), n_ring), math.nan)
        for k, r in enumerate(rows):
            if r["status"] == OK:
                out[k, :len(r[key])] = r[key]
        return out

    return xr.Dataset(
        {
            "mu_star_local": col("mu", "1", "local method <tau_theta_z>/<P_local>, radial mean beyond R_i"),
            "mu_star_local_sem": col("sem", "1", "blocked SE of mu_star_local over the snapshots"),
            "mu_star_local_zz": col("zz", "1", "radial mean beyond R_i of <tau_theta_z>/<sigma_zz>"),
            "radial_cell_dp": col("radial_cell_dp", "d_p", "ring width used (R_e in whole rings)"),
            "axial_cell_dp": col("axial_cell_dp", "d_p", "slab height used (the bed in whole slabs)"),
            "rings": col("rings", "1", "rings from the axis to R_e", int),
            "band_slabs": col("band_slabs", "1", "slabs whose centre lies in the shear zone", int),
            "status": ("cell_size_dp", np.array([r["status"] for r in rows], dtype=object),
                       {"long_name": f"'{OK}' or why the size gives no number"}),
            "profile_rho": (("cell_size_dp", "ring"), padded("rho"), {"units": "m", "long_name": "radius of the ring"}),
            "profile_local_friction": (("cell_size_dp", "ring"), padded("profile"),
                                       {"units": "1", "long_name": "local friction profile (Fig. 11) at this size"}),
        },
        coords={"cell_size_dp": ("cell_size_dp", np.asarray(cell_sizes_dp, dtype=float),
                                 {"units": "d_p", "long_name": "requested coarse-graining cell size"})},
    )


def run_cell_sizes(run_nc: Path, cell_sizes_dp: Sequence[float]) -> xr.Dataset:
    """The study for one FT4 run, from its run.nc (settings) and its work directory's snapshots."""
    with xr.open_dataset(run_nc) as ds:
        attrs = dict(ds.attrs)
    config, run = yaml.safe_load(attrs["config"]), json.loads(attrs["run_parameters"])
    setup = ft4_setup(config, run)
    workdir = Path(run_nc).parent / "work"
    snapshots = analysis.steady_snapshots(setup, workdir)
    out = local_method_by_cell_size(setup.geometry, setup.omega, analysis.shear_zone(setup, run),
                                    analysis.consolidated_base(workdir), snapshots, cell_sizes_dp)
    return out.assign_attrs(run=attrs["run_name"], configured_cell_dp=float(run["coarse_graining_cell_dp"]),
                            cup_radius_dp=setup.geometry.cup_radius / setup.geometry.diameter)


def converged_below(ds: xr.Dataset, tolerance: float) -> float:
    """The largest cell size [d_p] at and below which every pair's local mu* is within
    ``tolerance`` of its value at the finest size; NaN when only the finest is."""
    sizes = ds["cell_size_dp"].values
    order = np.argsort(sizes)  # finest first
    mu = ds["mu_star_local"].values[:, order]  # (pair, size)
    diff = np.abs(mu - mu[:, :1])
    ok = np.all(np.isfinite(diff) & (diff <= tolerance), axis=0)
    k = 0
    while k + 1 < len(ok) and ok[k + 1]:
        k += 1
    return float(sizes[order][k]) if k > 0 else math.nan


def study_dataset(table6: xr.Dataset, run_paths: dict[str, Path], cell_sizes_dp: Sequence[float],
                  tolerance: float) -> xr.Dataset:
    """Every ok Table 6 pair's run at every cell size (dimension ``pair`` as in table6.nc): the
    defaults' fill (``run``), not the mean over fills, since the cell size is a numerical knob of
    one run's analysis, not of the bed."""
    per_pair, configured, cup = [], set(), set()
    for k in range(table6.sizes["pair"]):
        name, status = str(table6["run"].values[k]), str(table6["status"].values[k])
        if status == OK and name in run_paths:
            one = run_cell_sizes(run_paths[name], cell_sizes_dp)
            configured.add(one.attrs["configured_cell_dp"])
            cup.add(one.attrs["cup_radius_dp"])
        else:  # the run gives no snapshots to coarse-grain: every size inherits its state
            one = xr.Dataset({"status": ("cell_size_dp", np.array([f"run {status}"] * len(cell_sizes_dp), dtype=object))},
                             coords={"cell_size_dp": np.asarray(cell_sizes_dp, dtype=float)})
        one.attrs = {}
        per_pair.append(one)
    ds = xr.concat(per_pair, dim="pair", join="outer")
    ds = ds.assign_coords(pair=table6["pair"].values)
    for var in ("mu", "mu_r", "mu_star_hss_P", "mu_star_hss_zz", "run"):
        ds[var] = table6[var]
    ds.attrs = {
        "title": "shearcal FT4: the local method's coarse-graining cell-size study (paper section 5.3)",
        "tolerance_mu_star": tolerance,
        "converged_below_cell_dp": converged_below(ds, tolerance),
        "configured_cell_dp": configured.pop() if len(configured) == 1 else math.nan,
        "cup_radius_dp": cup.pop() if len(cup) == 1 else math.nan,
        "paper_cell_sizes_dp": "7, 5.1, 3.9, 3.2 (3.2 chosen) in a cup of R_e = 50 d_p",
        **provenance_attrs(),
    }
    return ds


def _f(x: float, nd: int = 3) -> str:
    return f"{x:.{nd}f}" if math.isfinite(x) else "-"


def study_markdown(ds: xr.Dataset) -> str:
    tol, conv, conf = ds.attrs["tolerance_mu_star"], ds.attrs["converged_below_cell_dp"], ds.attrs["configured_cell_dp"]
    pairs = [f"({float(ds['mu'][k]):.2f}, {float(ds['mu_r'][k]):.2f})" for k in range(ds.sizes["pair"])]
    lines = [
        "# The local method's cell size (coarse-graining study)", "",
        f"Cup radius R_e = {ds.attrs['cup_radius_dp']:.0f} d_p; the paper: {ds.attrs['paper_cell_sizes_dp']}. "
        "Each size re-reads the same snapshots of the run; the cells used are the size adjusted to whole rings "
        "of R_e and whole slabs of the bed. Local mu* = <tau_theta_z>/<P_local> averaged over the rings beyond R_i "
        "(Table 6's third column), +- its blocked SE; in brackets tau/sigma_zz; d: against the finest size.", "",
        "| cell [d_p] | used: ring x slab [d_p] | rings | " + " | ".join(f"{p} local (zz) | d" for p in pairs) + " |",
        "|---|---|---|" + "---|---|" * len(pairs),
    ]
    finest = int(np.argmin(ds["cell_size_dp"].values))
    for j, size in enumerate(ds["cell_size_dp"].values):
        cells = ds.isel(cell_size_dp=j)
        used = (f"{float(cells['radial_cell_dp'].max()):.2f} x {float(cells['axial_cell_dp'].max()):.2f}"
                if np.isfinite(cells["radial_cell_dp"]).any() else "-")
        rings = int(cells["rings"].max()) if "rings" in cells and int(cells["rings"].max()) > 0 else "-"
        mark = " (configured)" if math.isclose(float(size), conf) else ""
        cols = []
        for k in range(ds.sizes["pair"]):
            c = cells.isel(pair=k)
            if str(c["status"].values) != OK:
                cols.append(f"{c['status'].values} | -")
                continue
            d = float(c["mu_star_local"]) - float(ds["mu_star_local"].isel(pair=k, cell_size_dp=finest))
            cols.append(f"{_f(float(c['mu_star_local']))} +- {_f(float(c['mu_star_local_sem']))} "
                        f"({_f(float(c['mu_star_local_zz']))}) | {d:+.3f}")
        lines.append(f"| {size:g}{mark} | {used} | {rings} | " + " | ".join(cols) + " |")
    lines.append("| HSS tau/P (tau/sigma_zz) | | | " + " | ".join(
        f"{_f(float(ds['mu_star_hss_P'][k]))} ({_f(float(ds['mu_star_hss_zz'][k]))}) |" for k in range(ds.sizes["pair"])) + " |")
    lines.append("")
    if math.isfinite(conv):
        verdict = (f"**Converged at cells of {conv:g} d_p and finer**: every pair's local mu* is within {tol:g} of "
                   "its value at the finest size.")
        if math.isfinite(conf):
            verdict += (f" The configured size, {conf:g} d_p, is inside that range." if conf <= conv + 1e-9 else
                        f" **The configured size, {conf:g} d_p, is outside it**: its Table 6 local mu* carries "
                        "the resolution error in the 'd' column.")
    else:
        verdict = f"**Not converged**: no size but the finest is within {tol:g} of the finest for every pair."
    lines += [verdict, ""]
    return "\n".join(lines)


def study_figure(ds: xr.Dataset, path: Path) -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    sizes = ds["cell_size_dp"].values
    for k in range(ds.sizes["pair"]):
        label = f"({float(ds['mu'][k]):.2f}, {float(ds['mu_r'][k]):.2f})"
        line = a.errorbar(sizes, ds["mu_star_local"][k], yerr=ds["mu_star_local_sem"][k], marker="o", capsize=3, label=label)
        if math.isfinite(float(ds["mu_star_hss_P"][k])):
            a.axhline(float(ds["mu_star_hss_P"][k]), ls="--", lw=0.8, color=line[0].get_color())
    if math.isfinite(ds.attrs["configured_cell_dp"]):
        a.axvline(ds.attrs["configured_cell_dp"], color="grey", lw=0.8, ls=":", label="configured")
    a.set(xlabel="coarse-graining cell size [d_p]", ylabel="local mu* = <tau_theta_z>/<P_local>",
          title="local mu* against cell size (dashed: HSS tau/P)")
    a.legend(fontsize=8)
    k0 = next((k for k in range(ds.sizes["pair"]) if np.isfinite(ds["mu_star_local"][k]).any()), 0)
    for j, size in enumerate(sizes):
        profile = ds["profile_local_friction"].isel(pair=k0, cell_size_dp=j) if "profile_local_friction" in ds else None
        if profile is not None and np.isfinite(profile).any():
            b.plot(ds["profile_rho"].isel(pair=k0, cell_size_dp=j) * 1e3, profile, marker=".", label=f"{size:g} d_p")
    b.set(xlabel="rho [mm]", ylabel="<tau_theta_z>/<P_local>",
          title=f"profiles at ({float(ds['mu'][k0]):.2f}, {float(ds['mu_r'][k0]):.2f})")
    b.legend(fontsize=8)
    fig.tight_layout()
    atomic.save_figure(fig, path)
    plt.close(fig)


def write_cell_size_study(table6_nc: Path, runs: list[Path], cell_sizes_dp: Sequence[float], tolerance: float,
                          out_nc: Path, out_md: Path, out_png: Path) -> xr.Dataset:
    with xr.open_dataset(table6_nc) as t:
        table6 = t.load()
    paths = {Path(p).parent.name: Path(p) for p in runs}
    ds = study_dataset(table6, paths, cell_sizes_dp, tolerance)
    atomic.write_netcdf(ds, out_nc)
    atomic.write_text(out_md, study_markdown(ds))
    study_figure(ds, out_png)
    return ds
