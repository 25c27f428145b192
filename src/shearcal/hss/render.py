"""Render LAMMPS inputs from ``lammps_inputs/`` templates and a run's config (one function).

Templates use ``@{name}`` placeholders (LAMMPS itself owns ``$`` and ``${}``). A placeholder
left unfilled is an error, so a template and its renderer cannot drift apart silently.
"""

from __future__ import annotations

import math
import string
from pathlib import Path

from shearcal.core.config import REPO_ROOT
from shearcal.core.contact import pair_coeff, pair_style
from shearcal.core.lammps_env import plugin_library
from shearcal.hss.setup import HssSetup, hss_setup, material_of

TEMPLATE_DIR = REPO_ROOT / "lammps_inputs"


class _AtTemplate(string.Template):
    delimiter = "@"


def render_template(name: str, values: dict) -> str:
    text = (TEMPLATE_DIR / name).read_text()
    try:
        return _AtTemplate(text).substitute({k: str(v) for k, v in values.items()})
    except KeyError as exc:  # a placeholder without a value
        raise KeyError(f"template {name}: no value for @{{{exc.args[0]}}}") from exc


def _g(x: float) -> str:
    return f"{x:.10g}"


def restart_interval(s: HssSetup) -> int:
    """Steps between the periodic restart files of a run: about 20 per run, on output steps."""
    return s.output_every * max(1, math.ceil(s.shear_steps / s.output_every / 20))


def render_hss_input(config: dict, run: dict, workdir: Path, *, resume_from: Path | None = None,
                     upto_step: int | None = None, restart_every: int | None = None) -> tuple[str, HssSetup]:
    """LAMMPS input text of one HSS run (fresh, or resuming the shear from a restart file).

    ``upto_step``: shear only up to this step (one chunk of a chunked run); default the whole run.
    ``restart_every``: steps between periodic restart files; default :func:`restart_interval`.
    """
    s = hss_setup(config, run)
    material = material_of(config, run)
    contact = config["contact"]
    pressure = float(run["pressure_Pa"])
    coeff_args = dict(
        engine=run["engine"],
        rolling_model=run["rolling_model"],
        pressure=pressure,
        eta_r=run["rolling_damping_eta_r"],
        rolling_stiffness_factor=s.rolling_stiffness_factor,
        tangential_damping=contact["tangential_damping"],
    )
    frictionless = pair_coeff(material, 0.0, 0.0, **coeff_args)
    frictional = pair_coeff(material, run["sliding_friction"], run["rolling_friction"], **coeff_args)
    gd = s.shear_rate
    # Mean-pressure control (eq 26) by isotropic dilation, dL/dt = L k (P/P_objective - 1),
    # clipped at max_rate, written as fix deform "variable" styles. fix deform/pressure of
    # LAMMPS 22Jul2025 stores a strain rate in h_rate, which corrupts ghost velocities under
    # remap v (fixed upstream later): a sheared packing blew up within 250 steps with it.
    # The rate and the six deform inputs come from the plugin's fix shearcal/pressure_rate
    # (defined before fix deform, so it runs first each step) as internal variables. It does
    # the operations of the equal-style chain it replaced (fix ave/time of the pressure,
    # v_erate_raw, v_erate_p, v_dLd = ld - v_L0d + dt*ld*f_prate, v_rLd = ld*f_prate) in the
    # same order, so the box follows bitwise the same path; re-parsing those formulas cost
    # ~17 us a step on every rank, the same on 1 and 2 ranks (tests/test_pressure_rate.py).
    def control_vars(gain: float, max_rate: float) -> str:
        return (f"fix             prate all shearcal/pressure_rate c_stress {_g(pressure)} {_g(gain)} "
                f"{_g(max_rate)} start L0x L0y L0z out dLx rLx dLy rLy dLz rLz")

    control = " ".join(f"{d} variable v_dL{d} v_rL{d}" for d in "xyz")
    # Compression: the gas is compressed at max_rate until P is within 20% of the objective,
    # then proportionally; shear uses the (gentler) pressure_gain, below the box's wave time.
    compress_rate = run["compression_strain_rate"] * gd
    compress_vars = control_vars(5.0 * compress_rate, compress_rate)
    shear_vars = control_vars(run["pressure_gain"] * gd, compress_rate)
    # fix deform measures "change in box length" from the box at the start of each run command:
    # re-capture it right before every run.
    mark_lengths = "\n".join(f"variable        L0{d} equal $(l{d})" for d in "xyz")
    restart_files = f"{workdir / 'restart.shear.a'} {workdir / 'restart.shear.b'}"
    # a restart at the end of every run command, so that the next chunk continues exactly there
    final_restart = f"write_restart   {workdir / 'restart.shear.end'}"
    settle_tol = config["runner"]["pressure_settle_tolerance"]

    if resume_from is None:
        L = s.box_length
        setup_block = "\n".join([
            "# ---- random gas without overlaps ------------------------------------------------------",
            f"region          box prism 0 {_g(L)} 0 {_g(L)} 0 {_g(L)} 0 0 0 units box",
            "create_box      1 box",
            f"create_atoms    1 random {run['particles']} {run['seed']} NULL overlap {_g(material.diameter)} maxtry 10000",
            f"set             type 1 diameter {_g(material.diameter)}",
            f"set             type 1 density {_g(material.density)}",
            f'if "$(count(all)) != {run["particles"]}" then &',
            '   "print \'SHEARCAL_FAIL insertion: only $(count(all)) particles fit without overlap\'" "quit 4"',
        ])
        compression_block = "\n".join([
            "# ---- frictionless isotropic compression to P_objective ----------------------------------",
            compress_vars,
            f"fix             press all deform 1 {control} remap x",
            f"variable        chunk loop {s.compression_max_chunks}",
            "label           compress_loop",
            mark_lengths,
            f"run             {s.compression_chunk_steps}",
            f'if "${{perr}} < {_g(settle_tol)}" then "jump SELF compressed"',
            "next            chunk",
            "jump            SELF compress_loop",
            'print           "SHEARCAL_FAIL pressure never settled: |P/P_objective - 1| = ${perr}"',
            "quit            3",
            "label           compressed",
            'print           "SHEARCAL_STAGE compressed phi = ${phi} P = ${P}"',
            "# friction on (mu, mu_r of the run), settle at P_objective before shearing",
            frictional,
            mark_lengths,
            f"run             {s.settle_steps}",
            "unfix           press",
            "unfix           prate",
        ])
        shear_start_block = "\n".join([
            "reset_timestep  0",
            f"variable        kebound equal {_g(s.kinetic_energy_bound)}",
            # Lees-Edwards streaming profile v_x = gamma_dot (z - z_mid) avoids a start-up shock.
            f"velocity        all ramp vx $(-{_g(gd)}*lz/2.0) $({_g(gd)}*lz/2.0) z $(zlo) $(zhi) sum yes units box",
            shear_vars,
            f"fix             shear all deform 1 xz erate {_g(gd)} {control} remap v flip yes",
            mark_lengths,
        ])
        series_mode, run_upto = "file", "upto"
    else:
        setup_block = f"read_restart    {resume_from}"
        compression_block = "# resumed from a restart: compression already done"
        shear_start_block = "\n".join([
            f"variable        kebound equal {_g(s.kinetic_energy_bound)}",
            frictional,
            shear_vars,
            f"fix             shear all deform 1 xz erate {_g(gd)} {control} remap v flip yes",
            mark_lengths,
            mark_lengths,
        ])
        series_mode, run_upto = "append", "upto"
    if restart_every is None:
        restart_every = restart_interval(s)
    # the plugin holds the pair style of the plugin engine and, for both engines, the pressure
    # controller's fix
    plugin_block = f"plugin          load {plugin_library()}"
    values = dict(
        plugin_block=plugin_block,
        pair_style=pair_style(run["engine"], contact["tangential_damping"]),
        setup_block=setup_block,
        pair_coeff_frictionless=frictionless,
        neighbor_skin=_g(0.1 * material.diameter),
        timestep=_g(s.timestep),
        pressure=_g(pressure),
        particle_volume=_g(math.pi / 6.0 * material.diameter**3),
        shear_rate=_g(gd),
        diameter=_g(material.diameter),
        compression_kinetic_energy_bound=_g(
            s.kinetic_energy_bound * max(1.0, run["compression_strain_rate"]) ** 2
        ),
        overlap_bound=_g(s.overlap_bound),
        thermo_every=s.output_every * 10,
        compression_block=compression_block,
        shear_start_block=shear_start_block,
        output_every=s.output_every,
        series_mode=series_mode,
        series_file=workdir / "series.txt",
        restart_cmd=f"restart         {restart_every} {restart_files}",
        shear_steps=s.shear_steps if upto_step is None else min(upto_step, s.shear_steps),
        run_upto=run_upto,
        final_restart=final_restart,
    )
    return render_template("hss.in", values), s
