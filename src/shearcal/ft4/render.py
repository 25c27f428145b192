"""The LAMMPS input of one FT4 cell run, from the stage templates in ``lammps_inputs/ft4/``."""

from __future__ import annotations

import math
from pathlib import Path

from shearcal.core.contact import pair_coeff, pair_style, wall_model
from shearcal.core.lammps_env import plugin_library
from shearcal.core.templates import render_stages
from shearcal.ft4.setup import Ft4Setup

FRESH_STAGES = ["header", "fill", "common", "place", "consolidate", "shear"]
RESUME_STAGES = ["header", "resume", "common", "shear"]
# a consolidation of its own, shared by the runs it suits (rule ft4_consolidate)
CONSOLIDATION_STAGES = ["header", "fill", "common", "place", "consolidate", "consolidation_done"]
FT4_STAGES = sorted(set(FRESH_STAGES) | set(RESUME_STAGES) | set(CONSOLIDATION_STAGES))

# where each loading scheme reads the normal stress its servo holds (the servo moves the base):
# the paper's at the base; the instrument's from above, head and lid over the cup's section
# (the head alone holding sigma pi R_e^2 would press the bed under it at (R_e/R_c)^2 sigma)
LOADING = {
    "paper": {"servo_wall": "base"},
    "instrument": {"servo_wall": "top"},
}

# steps between the fast compaction's jam checks (the load from above past 0.3 sigma): the
# base at its fast speed closes ~0.01 d_p of the default bed in this many steps, a tenth of the
# column's strain at sigma, so the jam is caught before it overshoots sigma
JAM_CHECK_EVERY = 20

# time-series columns of fix ave/time in shear.in (after the step column), with units
SERIES = [
    ("rotation", "deg", "head rotation angle"),
    ("head_torque", "N m", "axial torque on the head from the bed"),
    ("cup_torque", "N m", "axial torque on the bed from the cup side wall"),
    ("base_torque", "N m", "axial torque on the bed from the base"),
    ("head_force", "N", "axial force on the head from the bed (up positive)"),
    ("base_force", "N", "axial force on the bed from the base (up positive)"),
    ("cup_axial_force", "N", "axial force on the bed from the cup side wall (up positive)"),
    ("lid_force", "N", "axial force on the bed from the lid over the head-cup gap (up positive)"),
    ("cup_torque_blade_zone", "N m", "axial torque on the bed from the cup wall above the blades' lower edge"),
    ("base_height", "m", "height of the base above its start (the head turns at a fixed height)"),
    ("coordination", "1", "contacts per bed particle"),
    ("kinetic_energy", "J", "kinetic energy of the bed"),
    ("above_head", "1", "bed particles above the head disc (squeezed through the head-cup gap)"),
]


def _g(x: float) -> str:
    return f"{x:.10g}"


def ft4_values(config: dict, run: dict, workdir: Path, s: Ft4Setup, *, base_z0: float = 0.0) -> dict:
    """The one map of values every stage template of a run is filled from."""
    material = s.material
    g = s.geometry
    d = material.diameter
    contact = config["contact"]
    stress = float(run["normal_stress_Pa"])
    coeff_args = dict(
        engine=run["engine"], rolling_model=run["rolling_model"], pressure=stress,
        eta_r=run["rolling_damping_eta_r"], tangential_damping=contact["tangential_damping"],
    )
    loading = LOADING[run["loading"]]
    # servo speeds as strain rates of the bed: fast to 80% of sigma, then gentle
    servo_fast = run["servo_fast_strain_rate"] * g.bed_height
    servo_slow = run["servo_strain_rate"] * g.bed_height
    spacing = run["fill_spacing_dp"] * d
    return dict(
        plugin_library=plugin_library(),
        head_data=workdir / "head.data",
        consolidated_restart=workdir / "consolidated.restart",
        consolidated_state=workdir / "consolidated.txt",
        fill_radius=_g(g.cup_radius - 0.5 * spacing),
        fill_zlo=_g(0.5 * spacing),
        fill_zhi=_g(g.head_disc_z - 0.5 * g.head_particle_diameter - 0.5 * spacing),
        fill_spacing=_g(spacing),
        jitter=_g(0.5 * (spacing - d) * 0.9),
        head_clearance=_g(0.5 * (d + g.head_particle_diameter)),
        seed=run["seed"],
        diameter=_g(d),
        density=_g(material.density),
        pair_style=pair_style(run["engine"], contact["tangential_damping"]),
        pair_coeff_frictionless=pair_coeff(material, 0.0, 0.0, **coeff_args),
        pair_coeff_frictional=pair_coeff(material, run["sliding_friction"], run["rolling_friction"], **coeff_args),
        wall_model_frictionless=wall_model(material, 0.0, contact["tangential_damping"]),
        wall_model_frictional=wall_model(material, run["wall_friction"], contact["tangential_damping"]),
        neighbor_skin=_g(0.1 * d),
        timestep=_g(s.timestep),
        gravity=_g(run["gravity_m_s2"]),
        cup_radius=_g(g.cup_radius),
        base_z0=_g(base_z0),
        normal_stress=_g(stress),
        servo_wall=loading["servo_wall"],
        servo_fast=_g(servo_fast),
        servo_slow=_g(servo_slow),
        lid_z=_g(g.head_disc_z + 0.5 * g.head_particle_diameter),
        blade_bottom=_g(g.blade_bottom),
        disc_top=_g(g.head_disc_z + 0.5 * g.head_particle_diameter),
        leak_bound=int(run["leak_fraction_bound"] * s.bed_particles_estimate),
        rotation_period=_g(2.0 * math.pi / s.omega),
        consolidate_chunk_steps=run["consolidate_chunk_steps"],
        consolidate_max_chunks=run["consolidate_max_chunks"],
        # the fast phase: at most the slow phase's budget of steps, stopped at the jam
        consolidate_fast_steps=run["consolidate_chunk_steps"] * run["consolidate_max_chunks"],
        jam_check_every=JAM_CHECK_EVERY,
        stress_settle_tolerance=_g(run["stress_settle_tolerance"]),
        settle_kinetic_energy=_g(s.settle_kinetic_energy),
        # fix viscous gamma = m / tau [kg/s]: a bed particle's velocity decays over tau
        settle_damping_gamma=_g(material.mass / float(run["settle_damping_time_s"])),
        kinetic_energy_bound=_g(s.kinetic_energy_bound),
        overlap_bound=_g(s.overlap_bound),
        thermo_every=s.output_every * 10,
        output_every=s.output_every,
        sample_every=max(1, s.output_every // 10),
        samples_per_output=min(10, s.output_every),
        omega=_g(s.omega),
        discard_steps=s.discard_steps,
        steady_steps=s.steady_steps,
        dump_every=s.dump_every,
        dump_file=workdir / "snapshots.txt",
        contact_file=workdir / "contacts.txt",
        series_file=workdir / "series.txt",
        shear_start_file=workdir / "shear_start.txt",
    )


def render_consolidation(config: dict, run: dict, workdir: Path, s: Ft4Setup) -> str:
    """The input of a consolidation alone: fill, consolidate, write the restart, stop."""
    return render_stages("ft4", CONSOLIDATION_STAGES, ft4_values(config, run, workdir, s))


def render_input(config: dict, run: dict, workdir: Path, s: Ft4Setup, *, resume: dict | None = None) -> str:
    """The whole input of a fresh run, or of one resumed from the consolidated restart."""
    if resume is None:
        return render_stages("ft4", FRESH_STAGES, ft4_values(config, run, workdir, s))
    values = ft4_values(config, run, workdir, s, base_z0=resume["base_z"])
    return render_stages("ft4", RESUME_STAGES, values)

