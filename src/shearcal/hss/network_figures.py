"""HSS force networks (rule ``networks``): Fig. 8 (polar branch-vector PDFs, strong and weak
networks, xz plane), the HSS half of Fig. 9 (contact-force PDF, logarithmic bins) and the
fabric anisotropy of each run beside its mu*, from the runs' contacts.nc.

Branch vectors are taken as the paper takes them: from the particle positions, unwrapped across
the periodic Lees-Edwards box, those longer than d_p left out (:mod:`shearcal.networks`). They
are checked against LAMMPS's own image-in-contact vectors (``branch_vector`` of contacts.nc).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from shearcal import networks as nw
from shearcal.core import atomic
from shearcal.core.provenance import provenance_attrs

XZ = (0, 2)
NETWORKS = ("all", "strong", "weak")


def contact_set(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, float, int]:
    """Branch vectors (from positions, unwrapped, <= d_p) and |F| of every snapshot of a
    contacts.nc; the largest difference from pair/local's vectors [m]; contacts dropped."""
    d_p = float(ds.attrs["diameter_m"])
    counts = ds["contact_count"].values
    offsets = np.concatenate([[0], np.cumsum(counts)])
    index = {int(a): k for k, a in enumerate(ds["atom_id"].values)}
    branches, forces = [], []
    mismatch, dropped = 0.0, 0
    for s in range(len(counts)):
        sl = slice(offsets[s], offsets[s + 1])
        pos = ds["position"].values[s]
        i = np.array([index[int(a)] for a in ds["atom_i"].values[sl]], dtype=int)
        j = np.array([index[int(a)] for a in ds["atom_j"].values[sl]], dtype=int)
        b, f, kept = nw.unwrap_hss_branch_vectors(pos[i], pos[j], ds["box_length"].values[s], ds["box_tilt"].values[s],
                                                  d_p, forces=ds["force_magnitude"].values[sl])
        if kept.any():
            mismatch = max(mismatch, float(np.abs(b - ds["branch_vector"].values[sl][kept]).max()))
        dropped += int((~kept).sum())
        branches.append(b)
        forces.append(f)
    return np.concatenate(branches), np.concatenate(forces), mismatch, dropped


def analyse_run(ds: xr.Dataset, spec: dict) -> dict:
    """PDFs and fabric of one run's contacts (``spec``: the ``networks`` config section)."""
    b, f, mismatch, dropped = contact_set(ds)
    edges = nw.force_bin_edges(spec)
    strong = nw.network_split(f)
    out = {"force_pdf": nw.force_pdf(f, bins=edges),
           "angle_pdfs": nw.strong_weak_angle_pdfs(b, f, plane=XZ, bins=spec["angle_bins"]),
           "fabric": {"all": nw.fabric_anisotropy(b), "strong": nw.fabric_anisotropy(b[strong]),
                      "weak": nw.fabric_anisotropy(b[~strong])},
           "contacts": len(f), "strong_fraction": float(strong.mean()), "mismatch": mismatch, "dropped": dropped,
           "snapshots": int(ds.sizes["snapshot"])}
    return out


def network_summary(contacts: list[Path], spec: dict) -> xr.Dataset:
    """networks.nc: one entry per run (dimension ``run``), PDFs on their bins, fabric beside mu*."""
    names, rows = [], []
    for path in contacts:
        with xr.open_dataset(path) as ds:
            ds.load()
        names.append(ds.attrs["run_name"])
        row = {"attrs": dict(ds.attrs)}
        if ds.attrs.get("status") == "ok" and int(ds["contact_count"].sum()) > 0:
            row.update(analyse_run(ds, spec))
        rows.append(row)
    fbins = spec["force_bins"]
    abins = spec["angle_bins"]
    fedges = nw.force_bin_edges(spec)
    aedges = np.linspace(-math.pi, math.pi, abins + 1)
    n = len(names)
    force_density = np.full((n, fbins), np.nan)
    angle_density = np.full((n, len(NETWORKS), abins), np.nan)
    scal = {k: np.full(n, np.nan) for k in ("mu_star", "mu", "mu_r", "contacts", "snapshots", "strong_fraction",
                                            "mismatch", "dropped")}
    aniso = np.full((n, len(NETWORKS)), np.nan)
    major = np.full((n, len(NETWORKS)), np.nan)
    deviator = np.full((n, len(NETWORKS), 3, 3), np.nan)
    status = []
    for k, row in enumerate(rows):
        a = row["attrs"]
        status.append(str(a.get("status", "failed")))
        scal["mu_star"][k] = float(a.get("steady_mu_star_mean", np.nan))
        scal["mu"][k] = float(a.get("sliding_friction", np.nan))
        scal["mu_r"][k] = float(a.get("rolling_friction", np.nan))
        if "force_pdf" not in row:
            continue
        force_density[k] = row["force_pdf"].density
        for m, net in enumerate(NETWORKS):
            angle_density[k, m] = row["angle_pdfs"][net].density
            fab = row["fabric"][net]
            aniso[k, m], major[k, m], deviator[k, m] = fab.anisotropy, fab.major_angle, fab.deviator
        for key in ("contacts", "snapshots", "strong_fraction", "mismatch", "dropped"):
            scal[key][k] = row[key]

    def var(dims, values, units, long_name):
        return (dims, values, {"units": units, "long_name": long_name})

    ds = xr.Dataset(
        {
            "status": var(("run",), np.array(status, dtype=object), "1", "status of the contact dump (ok, failed, ...)"),
            "mu": var(("run",), scal["mu"], "1", "sliding friction mu"),
            "mu_r": var(("run",), scal["mu_r"], "1", "rolling friction mu_r"),
            "mu_star": var(("run",), scal["mu_star"], "1", "steady-state mu* = tau_xz/P of the HSS run (eq 28)"),
            "contacts": var(("run",), scal["contacts"], "1", "contacts analysed (all snapshots)"),
            "snapshots": var(("run",), scal["snapshots"], "1", "contact snapshots"),
            "strong_fraction": var(("run",), scal["strong_fraction"], "1", "share of contacts with |F| > <F>"),
            "dropped_contacts": var(("run",), scal["dropped"], "1", "contacts whose unwrapped branch vector is longer than d_p"),
            "branch_vector_mismatch": var(("run",), scal["mismatch"], "m",
                                          "largest |unwrapped position difference - pair/local image vector|"),
            "force_pdf": var(("run", "force_bin"), force_density, "1", "PDF of |F|/<F> (logarithmic bins)"),
            "force_bin_lower": var(("force_bin",), fedges[:-1], "1", "lower edge of the |F|/<F> bin"),
            "force_bin_upper": var(("force_bin",), fedges[1:], "1", "upper edge of the |F|/<F> bin"),
            "angle_pdf": var(("run", "network", "angle"), angle_density, "1/rad",
                             "PDF of the branch-vector angle psi in the xz plane"),
            "fabric_anisotropy": var(("run", "network"), aniso, "1",
                                     "fabric anisotropy sqrt(2/3 a_ij a_ij), a_ij = 15/2 deviator of <n_i n_j>"),
            "fabric_major_angle": var(("run", "network"), np.degrees(major), "degree",
                                      "direction of the fabric deviator's major axis in the xz plane (from +x towards +z)"),
            "fabric_deviator": var(("run", "network", "i", "j"), deviator, "1", "deviator of the fabric tensor <n_i n_j>"),
        },
        coords={"run": names, "network": list(NETWORKS),
                "force_bin": np.sqrt(fedges[:-1] * fedges[1:]), "angle": 0.5 * (aedges[:-1] + aedges[1:])},
    )
    ds["force_bin"].attrs.update(units="1", long_name="geometric centre of the |F|/<F> bin")
    ds["angle"].attrs.update(units="rad", long_name="branch-vector angle psi = atan2(b_z, b_x), bin centre")
    ds["network"].attrs.update(units="1", long_name="all contacts, strong (|F| > <F>), weak (|F| <= <F>)")
    ds["run"].attrs.update(units="1", long_name="HSS run name")
    ds.attrs.update(title="shearcal HSS force networks (paper Figs. 8-9)", plane="xz", **provenance_attrs())
    return ds


def _pair_label(mu: float, mu_r: float) -> str:
    return f"(mu, mu_r) = ({mu:.2f}, {mu_r:.2f})"


def plot_figure8(ds: xr.Dataset, out_png: Path) -> None:
    """Fig. 8: polar P(psi) in the xz plane, strong and weak networks, one panel per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = max(1, ds.sizes["run"])
    fig, axes = plt.subplots(1, n, subplot_kw={"projection": "polar"}, figsize=(3.3 * n, 3.6), squeeze=False)
    theta = np.append(ds["angle"].values, ds["angle"].values[0] + 2 * math.pi)
    for ax, k in zip(axes[0], range(ds.sizes["run"])):
        ax.fill_between(np.linspace(0, 2 * math.pi, 200), 0, 1 / (2 * math.pi), color="0.85", label="isotropic")
        for net, style in (("strong", "-"), ("weak", "--")):
            d = ds["angle_pdf"].isel(run=k).sel(network=net).values
            if np.all(np.isnan(d)):
                continue
            ax.plot(theta, np.append(d, d[0]), style, lw=1.4, label="SN (|F| > <F>)" if net == "strong" else "WN")
        ax.set_title(f"{_pair_label(float(ds['mu'][k]), float(ds['mu_r'][k]))}\nmu* = {float(ds['mu_star'][k]):.3f}",
                     fontsize=8)
        ax.set_xticks(np.radians([0, 45, 90, 135, 180, 225, 270, 315]))
        ax.set_xticklabels(["x", "45", "z", "135", "-x", "225", "-z", "315"], fontsize=7)
        ax.tick_params(axis="y", labelsize=6)
        ax.set_rlabel_position(100)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.suptitle("Fig. 8: P(psi) of branch vectors, xz plane [1/rad] (HSS)", fontsize=9)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=7, frameon=False)
    atomic.save_figure(fig, out_png)


def plot_figure9(ds: xr.Dataset, out_png: Path) -> None:
    """HSS half of Fig. 9: PDF of |F|/<F> on logarithmic bins, one line per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3.5, 2.8))
    for k in range(ds.sizes["run"]):
        d = ds["force_pdf"].isel(run=k).values
        if np.all(np.isnan(d)):
            continue
        ok = d > 0
        ax.loglog(ds["force_bin"].values[ok], d[ok], "o-", ms=2.5, lw=1,
                  label=f"HSS {_pair_label(float(ds['mu'][k]), float(ds['mu_r'][k]))}")
    ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("normalised contact force |F|/<F> [1]", fontsize=8)
    ax.set_ylabel("P(|F|/<F>) [1]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, frameon=False)
    ax.set_title("Fig. 9 (HSS half): contact-force PDF", fontsize=9)
    fig.tight_layout()
    atomic.save_figure(fig, out_png)


def fabric_markdown(ds: xr.Dataset, profile: str) -> str:
    lines = [f"# HSS force networks ({profile} profile)", "",
             "Fabric anisotropy a = sqrt(2/3 a_ij a_ij), a_ij = 15/2 dev<n_i n_j> (branch vectors from positions, "
             "unwrapped across the Lees-Edwards box, longer than d_p left out); major axis in the xz plane from +x "
             "towards +z. SN: |F| > <F>; WN: the rest.", "",
             "| run | status | mu | mu_r | mu* | contacts | snapshots | a (all) | a (SN) | a (WN) | major axis SN [deg] "
             "| major axis WN [deg] | SN share |", "|" + "---|" * 13]

    def f(x, fmt=".3f"):
        return "" if not np.isfinite(x) else format(x, fmt)

    for k, name in enumerate(ds["run"].values):
        a = ds["fabric_anisotropy"].isel(run=k)
        m = ds["fabric_major_angle"].isel(run=k)
        lines.append(f"| {name} | {ds['status'].values[k]} | {f(float(ds['mu'][k]), '.2f')} | {f(float(ds['mu_r'][k]), '.2f')} "
                     f"| {f(float(ds['mu_star'][k]))} | {f(float(ds['contacts'][k]), '.0f')} | {f(float(ds['snapshots'][k]), '.0f')} "
                     f"| {f(float(a.sel(network='all')))} | {f(float(a.sel(network='strong')))} | {f(float(a.sel(network='weak')))} "
                     f"| {f(float(m.sel(network='strong')), '.0f')} | {f(float(m.sel(network='weak')), '.0f')} "
                     f"| {f(float(ds['strong_fraction'][k]), '.2f')} |")
    return "\n".join(lines) + "\n"


def run_networks(spec: dict, profile: str, contacts: list[Path], out_nc: Path, out_md: Path, out_fig8: Path,
                 out_fig9: Path) -> xr.Dataset:
    ds = network_summary(contacts, spec)
    atomic.write_netcdf(ds, out_nc)
    atomic.write_text(out_md, fabric_markdown(ds, profile))
    plot_figure8(ds, out_fig8)
    plot_figure9(ds, out_fig9)
    return ds
