"""An FT4 run's results from its LAMMPS output: torque method, local method, flow state,
force networks and the torque balance (paper sections 4.2, 5.3; eqs. 29-32, 35)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from shearcal import networks
from shearcal.ft4.coarse_grain import (
    CylindricalGrid, bulk_friction_local_method, coarse_grain, radial_average, radial_profiles, velocity_theta_field,
)
from shearcal.ft4.flow_state import FlowCriterion, classify_flow
from shearcal.ft4.geometry import CellGeometry
from shearcal.ft4.output import read_snapshots
from shearcal.ft4.setup import Ft4Setup
from shearcal.ft4.torque_method import bulk_friction_torque_method, ring_torque, torque_weighted_mean

# cylindrical components of a Cartesian vector field at angle theta: (rho, theta, z) axes 0, 1, 2
NETWORK_PLANES = {"theta_z": (1, 2), "theta_rho": (1, 0), "rho_z": (0, 2)}


def shear_zone(setup: Ft4Setup, run: dict) -> tuple[float, float]:
    """The z band [m] of the shear zone: ``shear_zone_dp`` below the blades' lower edge, in
    the cell frame at the end of consolidation (the head does not move in z)."""
    g = setup.geometry
    lo, hi = run["shear_zone_dp"]
    return g.blade_bottom - hi * g.diameter, g.blade_bottom - lo * g.diameter


def torque_balance(series: xr.Dataset, window) -> float:
    """|<M_head on bed> + <M_cup> + <M_base>| / |<M_head on bed>| over the window [1]: the bed's
    angular momentum is steady, so the torques on it balance (the lid is frictionless)."""
    w = series.isel(time=window)
    on_bed = -w["head_torque"].mean()
    return float(abs(on_bed + w["cup_torque"].mean() + w["base_torque"].mean()) / abs(on_bed))


def _cylindrical(vectors: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Vectors (n, 3) in the local (rho, theta, z) frame at points (n, 3) about the z axis."""
    theta = np.arctan2(points[:, 1], points[:, 0])
    c, s = np.cos(theta), np.sin(theta)
    return np.column_stack([c * vectors[:, 0] + s * vectors[:, 1], -s * vectors[:, 0] + c * vectors[:, 1], vectors[:, 2]])


def network_dataset(snapshots, z_band: tuple[float, float], rho_range: tuple[float, float],
                    spec: dict) -> tuple[xr.Dataset, dict]:
    """Contact-force PDF and branch-vector PDFs (three planes, strong/weak) in the shear zone, on
    the bins of ``spec`` (the ``networks`` config section, the HSS networks' bins)."""
    branch, force = [], []
    for s in snapshots:
        mid = 0.5 * (s.contact_centre_i + s.contact_centre_j)
        rho = np.hypot(mid[:, 0], mid[:, 1])
        inside = (mid[:, 2] >= z_band[0]) & (mid[:, 2] <= z_band[1]) & (rho >= rho_range[0]) & (rho <= rho_range[1])
        branch.append(_cylindrical((s.contact_centre_i - s.contact_centre_j)[inside], mid[inside]))
        force.append(np.linalg.norm(s.contact_force[inside], axis=1))
    b, f = np.vstack(branch), np.concatenate(force)
    ds = xr.Dataset()
    if len(f) < 10:
        return ds, {"network_contacts": len(f)}
    pdf = networks.force_pdf(f, bins=networks.force_bin_edges(spec))
    ds["force_pdf"] = ("force_bin", pdf.density, {"units": "1", "long_name": "PDF of |F|/<F> in the shear zone"})
    ds = ds.assign_coords(force_bin=("force_bin", pdf.centres, {"units": "1", "long_name": "|F|/<F> (geometric bin centre)"}))
    ds["force_bin_width"] = ("force_bin", pdf.widths, {"units": "1", "long_name": "width of the |F|/<F> bin"})
    for plane, axes in NETWORK_PLANES.items():
        pdfs = networks.strong_weak_angle_pdfs(b, f, axes, bins=int(spec["angle_bins"]))
        for part, p in pdfs.items():
            ds[f"branch_pdf_{plane}_{part}"] = (
                "angle_bin", p.density,
                {"units": "1/rad", "long_name": f"PDF of the branch-vector angle on the {plane.replace('_', '-')} plane, {part} network"},
            )
        ds = ds.assign_coords(angle_bin=("angle_bin", pdfs["all"].centres, {"units": "rad", "long_name": "branch-vector angle"}))
    fabric = networks.fabric_anisotropy(b, plane=(1, 2))
    return ds, {"network_contacts": len(f), "force_pdf_fraction_in_range": pdf.count / len(f), "fabric_anisotropy": fabric.anisotropy,
                "fabric_major_angle_theta_z_deg": math.degrees(fabric.major_angle)}


def torque_budget(profiles: xr.Dataset, rho_edges: np.ndarray, plane_torque: float, cup_radius: float,
                  plane_shear_stress: float) -> dict:
    """The last steps from the shear-plane torque mu* to the local method's, in numbers.

    The torque weights the outer rings by rho^2, where the shear zone's normal stress is highest:
    ``torque_weighted_sigma_zz_Pa`` is the uniform sigma_zz with the profile's moment, and
    ``torque_method_weighted_sigma_mu_star`` the shear-plane tau over it. The coarse-grained
    tau_theta_z of the shear zone carries ``shear_zone_torque_fraction`` of the plane's torque
    (the rest is taken by the cup wall between the blades' edge and the zone, or by stress the
    zone's cells do not see); ``local_torque_weighted_mu_star`` is that torque's tau over the same
    sigma: the local method weighted as the torque method weights it."""
    sigma_w = torque_weighted_mean(profiles["normal_stress_zz"].values, rho_edges)
    zone_torque = ring_torque(profiles["shear_stress_theta_z"].values, rho_edges)
    disc = 2.0 * math.pi * cup_radius ** 3 / 3.0  # eq 31 over the cup's cross-section
    return {"torque_weighted_sigma_zz_Pa": sigma_w,
            "torque_method_weighted_sigma_mu_star": plane_shear_stress / sigma_w,
            "shear_zone_torque_fraction": zone_torque / plane_torque,
            "local_torque_weighted_mu_star": zone_torque / disc / sigma_w}


def steady_snapshots(setup: Ft4Setup, workdir: Path) -> list:
    """The run's dumped snapshots of its steady window (bed particles and their contacts)."""
    shear_start = int((workdir / "shear_start.txt").read_text().split()[0])
    return read_snapshots(workdir / "snapshots.txt", workdir / "contacts.txt", setup.timestep, shear_start)


def local_method(g: CellGeometry, omega: float, z_band: tuple[float, float], base_z: float, snapshots: list,
                 cell_size: float):
    """The local method (eq 35, Fig. 11, Table 6's third column) on cells of ``cell_size`` [m]
    from the consolidated base ``base_z`` to the head disc: the coarse-grained fields, the shear
    zone's (``z_band`` [m]) radial profiles and the bulk mu* beyond R_i, with the grid. Raises ValueError when
    no cell centre lies in the band (cells taller than the shear zone)."""
    grid = CylindricalGrid.regular(axis=(0.0, 0.0), rho_max=g.cup_radius, z_min=base_z,
                                   z_max=g.head_disc_z, cell_size=cell_size)
    fields = coarse_grain(grid, snapshots)
    profiles = radial_profiles(fields, z_band, omega, g.blade_tip_radius, cup_radius=g.cup_radius)
    local = bulk_friction_local_method(fields, z_band, omega, g.blade_tip_radius, rho_min=g.blade_root_radius,
                                       rho_max=g.cup_radius)
    return grid, fields, profiles, local


def consolidated_base(workdir: Path) -> float:
    """z of the base after the consolidation [m] (the grid's floor)."""
    return float((workdir / "consolidated.txt").read_text().split()[0])


def analyse_run(config: dict, run: dict, setup: Ft4Setup, series: xr.Dataset, workdir: Path) -> tuple[xr.Dataset, str, str]:
    """The run's Dataset (series, profiles, PDFs), its status and the reason."""
    g = setup.geometry
    discard_s = math.radians(float(run["discard_deg"])) / setup.omega
    window = series["time"].values >= discard_s
    attrs: dict = {"steady_start_time_s": discard_s, "steady_start_rotation_deg": float(run["discard_deg"])}
    if window.sum() < 10:
        return series, "failed", "fewer than 10 time-series rows in the steady window"
    # torque method (eqs 30-32): the paper's sigma from the base force, the instrument's from the
    # load from above (head and lid: what its servo holds)
    normal_force = (series["base_force"] if run["loading"] == "paper"
                    else series["head_force"] - series["lid_force"])
    torque_on_bed = -series["head_torque"].values
    tm = bulk_friction_torque_method(series["time"].values, torque_on_bed, normal_force.values, discard_s,
                                     g.blade_tip_radius, normal_stress_radius=g.blade_tip_radius)
    tm_cup = bulk_friction_torque_method(series["time"].values, torque_on_bed, normal_force.values, discard_s,
                                         g.blade_tip_radius, normal_stress_radius=g.cup_radius)
    attrs.update(tm.attrs())
    # the torque that crosses the shear plane under the blades (the head's, less what the cup
    # wall takes beside the blades) over the whole cross-section pi R_e^2, and the stress the
    # head and lid put on the bed from above: the torque method without the blade zone's wall
    plane_torque = torque_on_bed + series["cup_torque_blade_zone"].values
    top_force = (series["head_force"] + (-series["lid_force"])).values
    tm_plane = bulk_friction_torque_method(series["time"].values, plane_torque, top_force, discard_s,
                                           g.cup_radius, normal_stress_radius=g.cup_radius)
    attrs["torque_method_shear_plane_mu_star_mean"] = tm_plane.mu_star_mean
    attrs["torque_method_shear_plane_mu_star_sem"] = tm_plane.mu_star_sem
    attrs["blade_zone_cup_torque_fraction"] = float(np.mean(-series["cup_torque_blade_zone"].values[window])
                                                    / np.mean(torque_on_bed[window]))
    attrs["torque_method_cup_area_mu_star_mean"] = tm_cup.mu_star_mean
    # eq 30 with both stresses over the cup's cross-section pi R_e^2 (what the gap changes)
    attrs["torque_method_cup_section_mu_star_mean"] = bulk_friction_torque_method(
        series["time"].values, torque_on_bed, normal_force.values, discard_s, g.cup_radius,
        normal_stress_radius=g.cup_radius).mu_star_mean
    attrs["torque_balance_error"] = torque_balance(series, window)
    w = series.isel(time=window)
    attrs["cup_wall_load_fraction"] = float(-w["cup_axial_force"].mean() / w["base_force"].mean())
    attrs["lid_load_fraction"] = float(-w["lid_force"].mean() / w["base_force"].mean())
    attrs["head_to_base_stress_ratio"] = float(w["head_force"].mean() / w["base_force"].mean())
    # local method: coarse-grained snapshots of the steady window
    snapshots = steady_snapshots(setup, workdir)
    if not snapshots:
        return series, "failed", "no snapshot of the steady window"
    z_band = shear_zone(setup, run)
    cell = float(run["coarse_graining_cell_dp"]) * g.diameter
    grid, fields, profiles, local = local_method(g, setup.omega, z_band, consolidated_base(workdir), snapshots, cell)
    attrs.update(local.attrs())
    # the local method normalised as the HSS's tau/sigma_zz (the FT4's eqs 1-2 normalisation)
    attrs["local_method_mu_star_zz"] = radial_average(profiles["local_friction_zz"], g.blade_root_radius, g.cup_radius)
    attrs.update(torque_budget(profiles, grid.rho_edges, float(np.mean(plane_torque[window])), g.cup_radius,
                               tm_plane.shear_stress_mean))
    criterion = FlowCriterion.for_particles(g.diameter, near_depth_dp=tuple(run["flow_near_depth_dp"]),
                                            far_depth_dp=float(run["flow_far_depth_dp"]),
                                            rho_min=g.blade_root_radius, rho_max=g.blade_tip_radius)
    flow = classify_flow(velocity_theta_field(fields), setup.omega, g.blade_bottom, criterion)
    attrs.update(flow.attrs())
    nets, net_attrs = network_dataset(snapshots, z_band, (g.blade_root_radius, g.cup_radius), config["networks"])
    attrs.update(net_attrs)
    attrs.update({"shear_zone_z_lo_m": z_band[0], "shear_zone_z_hi_m": z_band[1], "snapshots": len(snapshots),
                  "coarse_graining_cell_m": cell, "blade_bottom_m": g.blade_bottom})
    ds = xr.merge([series, profiles.drop_vars([v for v in profiles.coords if v not in ("rho", "rho_star")],
                                              errors="ignore"), nets], combine_attrs="override")
    ds.attrs = {}
    ds.attrs.update({k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items()})
    status, reason = "ok", ""
    n0 = int(series["above_head"].max())
    if not flow.ok:
        status, reason = flow.state, flow.reason
    elif attrs["torque_balance_error"] > float(run["torque_balance_tolerance"]):
        status, reason = "unstable", f"torque balance off by {attrs['torque_balance_error']:.3f}"
    elif n0 > int(run["leak_fraction_bound"] * setup.bed_particles_estimate):
        status, reason = "failed", f"{n0} bed particles escaped above the head"
    if status == "ok":
        ds.attrs["mu_star_torque"] = tm.mu_star_mean
        ds.attrs["mu_star_local"] = local.mu_star
    else:  # a failed flow is recorded by its state, never as a mu*
        for key in [k for k in ds.attrs if "mu_star" in k]:
            del ds.attrs[key]
    return ds, status, reason
