"""Load and validate a shearcal config; resolve HSS runs; name runs by their physics.

Validation happens before any simulation: :func:`load_config` raises :class:`ConfigError` with
the offending key, its value and the allowed range (taken from ``config/schema.yaml``).
"""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from shearcal.core.measurements import read_measurements
from shearcal.core.contact import epsd_as_sds
from shearcal.core.numerics import largest_overlap, material_of, run_shear_rate, run_timestep
from shearcal.core.yaml_io import REPO_ROOT, SCHEMA_PATH, ConfigError, UnknownNameError, _Yaml12Loader, read_yaml, yaml12_scalar  # noqa: F401

# Overlay semantics (config/config.yaml, then each overlay, then --config): mappings merge key by
# key as Snakemake merges config files; lists and scalars replace; a key set to null is removed.
# A study and a convergence knob are replaced whole, never merged: a smoke study of the same name
# must not inherit the default study's base or axes. So is a measurement's source (a file or the
# numbers): an overlay giving mu_star must not keep the base's file, which would win.
REPLACED_WHOLE = (("studies", "*"), ("convergence", "knobs", "*"), ("calibration", "experiment"),
                  ("calibration", "sliding"))


def merge_layers(base: dict, overlay: dict, _path: tuple = ()) -> dict:
    """``base`` updated by ``overlay`` (new dict; inputs untouched)."""
    out = copy.deepcopy(base)
    for key, value in overlay.items():
        path = (*_path, key)
        whole = any(len(p) == len(path) and all(a in ("*", b) for a, b in zip(p, path)) for p in REPLACED_WHOLE)
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict) and not whole:
            out[key] = merge_layers(out[key], value, path)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _non_finite(node: Any, path: str = "") -> list[str]:
    """Keys holding NaN or +-Inf (JSON schema's number type lets them through its ranges)."""
    if isinstance(node, dict):
        return [k for key, v in node.items() for k in _non_finite(v, f"{path}.{key}" if path else str(key))]
    if isinstance(node, list):
        return [k for i, v in enumerate(node) for k in _non_finite(v, f"{path}[{i}]")]
    if isinstance(node, float) and not math.isfinite(node):
        return [f"config key '{path}': {node} is not a finite number"]
    return []


def _key_path(error: jsonschema.ValidationError) -> str:
    return ".".join(str(p) for p in error.absolute_path) or "<top level>"


def _schema_description(schema: dict, error: jsonschema.ValidationError) -> str:
    desc = error.schema.get("description") if isinstance(error.schema, dict) else None
    return f" ({desc.strip()})" if desc else ""


def load_schema(path: str | Path = SCHEMA_PATH) -> dict:
    return read_yaml(path)


# JSON schema's "integer" accepts 300.0 (a float with no fraction); LAMMPS does not ("Expected
# integer"), and YAML reads 300 as an int: a count written with a decimal point is refused.
_TYPES = jsonschema.Draft202012Validator.TYPE_CHECKER.redefine(
    "integer", lambda checker, x: isinstance(x, int) and not isinstance(x, bool))
_Validator = jsonschema.validators.extend(jsonschema.Draft202012Validator, type_checker=_TYPES)


def _error_line(schema: dict, err: jsonschema.ValidationError) -> str:
    line = f"config key '{_key_path(err)}': {err.message}{_schema_description(schema, err)}"
    if err.validator == "type" and isinstance(err.instance, float) and float(err.instance).is_integer():
        line += f" -- a count: write {int(err.instance)}, without the decimal point"
    elif err.validator == "maxLength":  # the message would repeat the whole value
        line = (f"config key '{_key_path(err)}': {len(err.instance)} characters, more than {err.validator_value}"
                f"{_schema_description(schema, err)} -- give a shorter one")
    elif err.validator == "additionalProperties" and isinstance(err.schema, dict) and err.schema.get("properties"):
        line += f" -- known keys: {', '.join(err.schema['properties'])}"
    return line


def _fill_defaults(instance: Any, schema: dict, root: dict) -> None:
    """Insert the schema's ``default`` values for missing keys (objects only)."""
    if "$ref" in schema:
        ref = schema["$ref"].removeprefix("#/").split("/")
        target = root
        for part in ref:
            target = target[part]
        schema = target
    if not isinstance(instance, dict):
        return
    props = schema.get("properties", {})
    for key, sub in props.items():
        if key not in instance and "default" in sub:
            instance[key] = copy.deepcopy(sub["default"])
        if key in instance:
            _fill_defaults(instance[key], sub, root)
    extra = schema.get("additionalProperties")
    if isinstance(extra, dict):
        for key, value in instance.items():
            if key not in props:
                _fill_defaults(value, extra, root)


def validate_config(config: dict, schema_path: str | Path = SCHEMA_PATH) -> dict:
    """Validate ``config`` against the schema (and cross-key rules); return it with defaults."""
    schema = load_schema(schema_path)
    config = copy.deepcopy(config)
    bad = _non_finite(config)
    if bad:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(bad))
    validator = _Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: [str(p) for p in e.absolute_path])
    if errors:
        lines = [_error_line(schema, err) for err in errors]
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(lines))
    _fill_defaults(config, schema, schema)
    config.setdefault("studies", {})
    for i, _ in enumerate(config["hss"]["runs"]):
        _check_run(resolve_hss_run(config, i), f"hss.runs[{i}]", config)
    for study in config["studies"]:
        # a study on the recommended settings is checked on hss.defaults (the settings come later)
        for run in study_runs(config, study, {} if uses_recommended(config, study) else None):
            _check_run(run, f"studies.{study} (run {hss_run_name(run)})", config)
    for knob, spec in config.get("convergence", {}).get("knobs", {}).items():
        named = [(f"convergence.knobs.{knob}.study", spec["study"])]
        named += [(f"convergence.knobs.{knob}.also.{case}", s) for case, s in spec.get("also", {}).items()]
        for key, study in named:
            if study not in config["studies"]:
                raise ConfigError(f"config key '{key}' = '{study}': no such study under 'studies' "
                                  f"(known: {', '.join(sorted(config['studies'])) or 'none'})")
    if config.get("calibration"):
        _check_calibration(config)
    elif config.get("sweep"):
        raise ConfigError("config key 'sweep': the sweep runs on the calibration's base; give a 'calibration' section")
    if (config.get("shear_test") or {}).get("calibrated_pair") and not config.get("calibration"):
        raise ConfigError("config key 'shear_test.calibrated_pair': the shear test at the calibrated pair needs a "
                          "'calibration' section (its pair and its pressure)")
    hss_runs_by_name(config)  # duplicate names with different settings are an error
    net = config.get("networks") or {}
    if net.get("force_range") and not net["force_range"][0] < net["force_range"][1]:
        raise ConfigError(f"config key 'networks.force_range' = {net['force_range']}: must be ascending")
    if net.get("angle_bins", 2) % 2:
        raise ConfigError(f"config key 'networks.angle_bins' = {net['angle_bins']}: must be even "
                          "(a contact counts in both of its directions)")
    network_runs(config)
    return config


# The stated bound behind calibration.reachable_mu_star's default [0.08, 0.75] (a cheap one, from
# the physics, not from this box's runs): monodisperse spheres in quasi-static simple shear.
REACHABLE_MU_STAR_NOTE = ("monodisperse spheres in quasi-static simple shear read mu* ~0.1 without friction and stay "
                          "below ~0.7 even with strong rolling resistance")


def _check_calibration(config: dict) -> None:
    """The measurements readable and sane, the ranges ordered, the runs valid: all before any run."""
    cal = config["calibration"]
    measured = read_measurements(cal)
    for key in ("mu_range", "mu_r_range", "reachable_mu_star"):
        lo, hi = cal[key]
        if not lo < hi:
            raise ConfigError(f"config key 'calibration.{key}' = {cal[key]}: must be [lower, upper] with lower < upper")
    # knowable before the design runs: the prior's mean inside the box, mu*_exp within reach, the budget
    lo, hi = cal["mu_range"]
    if not lo <= measured.mu <= hi:
        raise ConfigError(f"calibration.sliding ({cal['sliding'].get('file', 'mu')}): the sliding test's mu = {measured.mu:.3g} "
                          f"lies outside calibration.mu_range {cal['mu_range']}, the box the design searches: widen mu_range "
                          "to hold it (or check the sliding test)")
    lo, hi = cal["reachable_mu_star"]
    if not lo <= measured.mu_star <= hi:
        where = cal["experiment"].get("file") or cal["experiment"].get("yield_locus_file", "calibration.experiment.mu_star")
        raise ConfigError(f"{where}: mu*_exp = {measured.mu_star:g} lies outside calibration.reachable_mu_star {cal['reachable_mu_star']}, "
                          f"what no (mu, mu_r) in the box reaches ({REACHABLE_MU_STAR_NOTE}): check the measurement, or "
                          "widen calibration.reachable_mu_star for a box known to reach it")
    pressure = merge_run(config, cal["base"])["pressure_Pa"]
    if math.isfinite(measured.pre_shear_stress_Pa) and abs(measured.pre_shear_stress_Pa / pressure - 1.0) > 1e-9:
        raise ConfigError(f"calibration.experiment.yield_locus_file ({cal['experiment']['yield_locus_file']}): its pre-shear "
                          f"stress {measured.pre_shear_stress_Pa:g} Pa is not the calibration runs' pressure_Pa {pressure:g}: "
                          f"set calibration.base.pressure_Pa: {measured.pre_shear_stress_Pa:g} (mu* depends on the stress)")
    if cal["initial_runs"] > cal["max_runs"]:
        raise ConfigError(f"config key 'calibration.initial_runs' = {cal['initial_runs']}: more than calibration.max_runs = "
                          f"{cal['max_runs']}, the design's whole budget: lower initial_runs or raise max_runs")
    for mu in cal["mu_range"]:
        for mu_r in cal["mu_r_range"]:
            for E in [None, *cal["report_E"]]:
                _check_run(calibration_run(config, mu, mu_r, E), "calibration.base" + (f" at report_E {E:g}" if E else ""),
                           config)
    sweep = config.get("sweep") or {}
    for key, rng in (("mu", cal["mu_range"]), ("mu_r", cal["mu_r_range"])):
        outside = [v for v in sweep.get(key, []) if not rng[0] - 1e-12 <= v <= rng[1] + 1e-12]
        if outside:
            raise ConfigError(f"config key 'sweep.{key}': {outside} outside calibration.{key}_range {rng}")


ENGINE_ROLLING_MODELS = {"native": ("none", "sds"), "plugin": ("none", "cdt", "epsd", "epsd2")}


# What the convergence studies validated (docs/measured): time steps of 0.1-0.5 Rayleigh times
# agree within +-0.003 in mu*, while 1.0 T_R is stable but reads mu* ~11% low (N = 250, 3 seeds);
# the particle-number knob starts at N = 250. Outside this, a run is refused unless allowed.
MAX_VALIDATED_TIMESTEP_RAYLEIGH = 0.5
MIN_VALIDATED_PARTICLES = 250


def unvalidated_numerics(config: dict, run: dict) -> list[str]:
    """Why ``run``'s numerics lie outside the validated range (empty: inside)."""
    reasons = []
    ratio = run_timestep(config, run) / material_of(config, run).rayleigh_time()
    if ratio > MAX_VALIDATED_TIMESTEP_RAYLEIGH * (1 + 1e-9):
        reasons.append(f"time step {ratio:.3g} Rayleigh times > {MAX_VALIDATED_TIMESTEP_RAYLEIGH} (stable is not accurate: "
                       f"mu* reads ~11% low at 1.0)")
    if run["particles"] < MIN_VALIDATED_PARTICLES:
        reasons.append(f"N = {run['particles']} < {MIN_VALIDATED_PARTICLES}, the smallest box the N knob measured")
    return reasons


# Plausibility before any run (issue 26.5): values a typo gives (E in GPa written as Pa, a
# restitution of 1e-9) refused with the predicted number; `unvalidated_numerics: true` lets a
# deliberate extreme through. The overlap's bound is the runner's own (runner.max_overlap_fraction).
# The collision tests check e = 0.5-0.9 (tests/test_contact_native.py); below 0.1 the dashpot is
# near critical (|beta| > 0.59 of eq 11, -> 1 as e -> 0), outside what the law was checked for,
# and below measured granular materials (~0.1-0.95).
MIN_PLAUSIBLE_RESTITUTION = 0.1
# Below the lightest bulk solids (silica aerogel, ~1-3 kg/m3; air is 1.2): a lighter particle
# is a slip of units or exponent, not a material.
MIN_PLAUSIBLE_DENSITY_KG_M3 = 1.0
# Time steps per period of the rolling spring (k_r at the mean contact, on the rolling inertia
# I_r of eq 24): 2 pi is omega dt = 1, half velocity Verlet's stability limit omega dt = 2, the
# margin for contacts stiffer than the mean one (k_r ~ delta^(1/2)).
MIN_STEPS_PER_ROLLING_PERIOD = 2 * math.pi
ROLLING_SPRING_MODELS = ("sds", "epsd", "epsd2")  # cdt has no rolling spring


def run_predictions(config: dict, run: dict) -> dict[str, float]:
    """What the config predicts of ``run`` before it runs: the largest overlap [d_p], the
    collision time t_bc and the time step [s], the rolling spring's steps per period (inf
    without one)."""
    material = material_of(config, run)
    pressure = float(run["pressure_Pa"])
    dt = run_timestep(config, run)
    out = {"largest_overlap_dp": largest_overlap(material, pressure) / material.diameter,
           "collision_time": material.binary_collision_time(run_shear_rate(config, run)), "timestep": dt,
           "rolling_steps_per_period": math.inf}
    if run["rolling_friction"] > 0 and run["rolling_model"] in ROLLING_SPRING_MODELS:
        k_r = epsd_as_sds(material, run["rolling_friction"], pressure, run["rolling_damping_eta_r"],
                          rolling_stiffness_factor(config, run)).rolling_stiffness
        out["rolling_steps_per_period"] = 2 * math.pi * math.sqrt(material.rolling_inertia / k_r) / dt
    return out


def overlap_beyond_bound(config: dict, run: dict) -> str:
    """Why ``run`` would be stopped as unstable by its overlap ('' if it would not): the predicted
    largest overlap against runner.max_overlap_fraction, the runner's own bound. Not for
    unvalidated_numerics to let through (the runner would stop the run anyway): the bound is."""
    largest, bound = run_predictions(config, run)["largest_overlap_dp"], config["runner"]["max_overlap_fraction"]
    if largest <= bound:
        return ""
    return (f"predicted largest overlap {largest:.3g} d_p (Hertz at P = {run['pressure_Pa']:g} Pa, E = "
            f"{run['youngs_modulus_Pa']:g} Pa) > runner.max_overlap_fraction = {bound:g}, where the runner stops a run "
            f"as unstable: raise E (a GPa written as Pa?) or lower P; for a deliberate extreme raise "
            f"runner.max_overlap_fraction (unvalidated_numerics does not lift the runner's bound)")


def implausible_run(config: dict, run: dict) -> list[str]:
    """Why ``run``'s config is implausible (empty: plausible), each with its number and the way
    out; unvalidated_numerics: true lets these through (the overlap: overlap_beyond_bound)."""
    m, reasons = config["material"], []
    p = run_predictions(config, run)
    if m["restitution"] < MIN_PLAUSIBLE_RESTITUTION:
        reasons.append(f"material.restitution = {m['restitution']:g} < {MIN_PLAUSIBLE_RESTITUTION}, below what the "
                       f"contact law's damping was checked for (a near-critical dashpot)")
    if m["density_kg_m3"] < MIN_PLAUSIBLE_DENSITY_KG_M3:
        reasons.append(f"material.density_kg_m3 = {m['density_kg_m3']:g} < {MIN_PLAUSIBLE_DENSITY_KG_M3:g}, lighter than "
                       f"any bulk solid (kg/m3: glass is 2500)")
    if p["rolling_steps_per_period"] < MIN_STEPS_PER_ROLLING_PERIOD:
        reasons.append(f"the rolling spring (rolling_stiffness_factor {rolling_stiffness_factor(config, run):g}) swings "
                       f"in {p['rolling_steps_per_period']:.3g} time steps of {p['timestep']:.3g} s, fewer than "
                       f"{MIN_STEPS_PER_ROLLING_PERIOD:.3g} (2 pi: unstable integration): lower the factor")
    return reasons


def _check_run(run: dict, where: str, config: dict | None = None) -> None:
    """Cross-key rules the schema cannot express."""
    allowed = ENGINE_ROLLING_MODELS[run["engine"]]
    if run["rolling_model"] not in allowed:
        raise ConfigError(
            f"config key '{where}.rolling_model' = '{run['rolling_model']}': engine '{run['engine']}' "
            f"offers {', '.join(allowed)}"
        )
    if run["steady_strain_min"] >= run["strain"]:
        raise ConfigError(
            f"config key '{where}.steady_strain_min' = {run['steady_strain_min']}: must be below "
            f"'strain' = {run['strain']} so that a steady window exists"
        )
    if run["output_interval_strain"] * 20 > run["strain"] - run["steady_strain_min"]:
        raise ConfigError(
            f"config key '{where}.output_interval_strain' = {run['output_interval_strain']}: the steady "
            f"window (strain - steady_strain_min) must hold at least 20 samples for block averaging"
        )
    too_deep = overlap_beyond_bound(config, run) if config is not None else ""
    if too_deep:
        raise ConfigError(f"config key '{where}': implausible: {too_deep}")
    if config is not None and not run.get("unvalidated_numerics", False):
        reasons = unvalidated_numerics(config, run)
        if reasons:
            raise ConfigError(f"config key '{where}': numerics outside the validated range: {'; '.join(reasons)}. "
                              f"Set unvalidated_numerics: true on the run (or its study's base) to run it anyway; "
                              f"its results are then marked numerics_validated = 0")
        reasons = implausible_run(config, run)
        if reasons:
            raise ConfigError(f"config key '{where}': implausible: {'; '.join(reasons)}. A deliberate extreme: set "
                              f"unvalidated_numerics: true on the run (or its study's base, or hss.defaults)")


DEFAULT_CONFIG = REPO_ROOT / "config" / "config.yaml"


def layered_config(*overlays: str | Path, overrides: dict | None = None, base: str | Path = DEFAULT_CONFIG) -> dict:
    """The raw (unvalidated) config: ``base``, then each overlay file, then ``overrides``.

    The order is Snakemake's: the Snakefile's configfile, each --configfile in turn, --config.
    """
    layers = [Path(base)] + [Path(o) for o in overlays if Path(o).resolve() != Path(base).resolve()]
    config: dict = {}
    for path in layers:
        raw = read_yaml(path)
        if raw is None:
            continue
        if not isinstance(raw, dict):
            raise ConfigError(f"{path}: a config must be a YAML mapping")
        config = merge_layers(config, raw)
    if overrides:
        config = merge_layers(config, _override_values(dict(overrides)))
    return config


def _override_values(value: Any, path: str = "") -> Any:
    """--config values read as YAML 1.2 (yaml12_scalar); one that is not YAML is a ConfigError
    naming its key, not a parser's traceback."""
    if isinstance(value, dict):
        return {k: _override_values(v, f"{path}.{k}" if path else str(k)) for k, v in value.items()}
    if isinstance(value, list):
        return [_override_values(v, f"{path}[{i}]") for i, v in enumerate(value)]
    try:
        return yaml12_scalar(value)
    except yaml.YAMLError as exc:
        why = " ".join(str(getattr(exc, "problem", None) or exc).split())
        raise ConfigError(f"--config {path}={value}: not YAML ({why}); quote the whole value for the shell, "
                          f"e.g. --config '{path.split('.')[0]}={{key: value}}'") from None


def layers_that_broke(error: ConfigError, overlays: tuple, overrides: dict | None, build, check=None) -> ConfigError:
    """``error`` (of the whole layering) with the layer that first made the config invalid named:
    ``build(overlays, overrides)`` validated after each layer in turn (the error path only). With
    fewer than two layers on the base, ``error`` as it is."""
    steps = [(o, overlays[:i + 1], None) for i, o in enumerate(overlays)] + ([("--config", overlays, overrides)] if overrides else [])
    if len(steps) < 2:
        return error

    def fails(layers, over) -> bool:
        try:
            config = build(layers, over)
            if check is not None:
                check(config)
        except ConfigError:
            return True
        return False

    for k, (name, layers, over) in enumerate(steps):
        if fails(layers, over):
            if k == 0:
                return error
            before = " + ".join(["the base config"] + [str(s[0]) for s in steps[:k]])
            # the earlier overlays without which this layer is valid: the ones it disagrees with
            partners = [str(o) for j, o in enumerate(overlays[:k])
                        if not fails(tuple(x for i, x in enumerate(layers) if i != j), over)]
            pair = f"; without {' or '.join(partners)} it is valid: change one of the two" if partners else ""
            return ConfigError(f"{error} -- made invalid by layering {name} on {before} (valid up to there{pair})")
    return error


# the config keys that name files of the workflow's own (measurements): relative to its source
DATA_FILE_KEYS = (("calibration", "experiment", "file"), ("calibration", "experiment", "yield_locus_file"),
                  ("calibration", "sliding", "file"))


def load_config(*overlays: str | Path, overrides: dict | None = None, source: str | Path | None = None,
                absolute_data: bool = False) -> dict:
    """config/config.yaml layered with ``overlays`` and ``overrides``, validated (raises
    :class:`ConfigError`). ``load_config('config/smoke.yaml')`` is the smoke profile.

    ``source``: the workflow's own folder (its config/, data/): the base config and the schema
    come from there (None: this checkout's). ``absolute_data``: relative measurement paths made
    absolute into ``source``, for work that happens elsewhere (``snakemake --directory``)."""
    build = lambda layers, over: _load_config(layers, over, source, absolute_data)  # noqa: E731
    try:
        return build(overlays, overrides)
    except ConfigError as exc:
        raise layers_that_broke(exc, overlays, overrides, build) from None


def _load_config(overlays: tuple, overrides: dict | None, source: str | Path | None, absolute_data: bool) -> dict:
    source = Path(source) if source is not None else REPO_ROOT
    config = layered_config(*overlays, overrides=overrides, base=source / "config" / "config.yaml")
    for keys in DATA_FILE_KEYS if absolute_data else ():
        node = config
        for key in keys[:-1]:
            node = node.get(key) if isinstance(node, dict) else None
        if isinstance(node, dict) and isinstance(node.get(keys[-1]), str) and not Path(node[keys[-1]]).is_absolute():
            node[keys[-1]] = str(source / node[keys[-1]])
    return validate_config(config, source / "config" / "schema.yaml")


def canonical_run(run: dict) -> dict:
    """Name irrelevant settings one way: no rolling friction -> model none; no dashpot -> eta_r 0."""
    run = dict(run)
    if run["rolling_friction"] == 0:
        run["rolling_model"] = "none"
    if run["rolling_model"] in ("none", "cdt"):  # no rolling dashpot in these laws
        run["rolling_damping_eta_r"] = 0.0
    if run["rolling_model"] in ("none", "cdt"):  # no rolling spring to scale either
        run.pop("rolling_stiffness_factor", None)
    return run


def rolling_stiffness_factor(config: dict, run: dict) -> float:
    """The run's multiplier on the rolling stiffness: its own, else contact's (the default)."""
    return float(run.get("rolling_stiffness_factor", config["contact"]["rolling_stiffness_factor"]))


# Settings that are in the name proper (the physics); any other setting that differs from
# hss.defaults goes into the name's numerics tag, so that two runs never share a name.
NAMED_KEYS = ("engine", "rolling_model", "rolling_damping_eta_r", "sliding_friction", "rolling_friction",
              "youngs_modulus_Pa", "particles", "inertial_number")
_TAGS = {"timestep_fraction": "dt", "timestep_rule": "", "strain": "g", "seed": "s", "pressure_Pa": "P",
         "steady_strain_min": "w", "output_interval_strain": "out", "initial_solid_fraction": "phi0",
         "compression_strain_rate": "cr", "pressure_gain": "k", "rolling_stiffness_factor": "kr",
         "adaptive_sem_target": "se", "adaptive_chunk_strain": "ch", "stress_control": ""}
# a setting that is a word, not a magnitude: its tag
_WORD_TAGS = {"stress_control": {"mean_pressure": "sP", "normal_stress": "szz"}}


def numerics_tag(run: dict, defaults: dict) -> str:
    """Readable tag of the non-physics settings that differ from the defaults ('' if none)."""
    parts = []
    if run["timestep_rule"] != defaults["timestep_rule"] or run["timestep_fraction"] != defaults["timestep_fraction"]:
        parts.append(f"dt{run['timestep_rule'][0]}{format_number(run['timestep_fraction'])}")
    for key, short in _TAGS.items():
        if key.startswith("timestep"):
            continue
        if run.get(key, defaults.get(key)) != defaults.get(key):
            # a seed is a label, not a magnitude: all its digits (4 significant ones would give
            # seeds 10007 and 10010 one name)
            if key in _WORD_TAGS:
                parts.append(_WORD_TAGS[key][run[key]])
                continue
            value = str(int(run[key])) if key == "seed" else format_number(run[key])
            parts.append(f"{short}{value}")
    return "_".join(parts)


def stress_control_of(name: str) -> str:
    """The stress control a run name spells (its numerics tag; the paper's unless tagged)."""
    tag = parse_hss_run_name(name)["numerics_tag"].split("_")
    return next((k for k, short in _WORD_TAGS["stress_control"].items() if short in tag), "mean_pressure")


def merge_run(config: dict, *overrides: dict) -> dict:
    """hss.defaults, then each override in turn; E from the material unless overridden."""
    defaults = dict(config["hss"]["defaults"])
    defaults.setdefault("youngs_modulus_Pa", config["material"]["youngs_modulus_Pa"])
    defaults.setdefault("rolling_stiffness_factor", config["contact"]["rolling_stiffness_factor"])
    run = dict(defaults)
    for o in overrides:
        run.update(o)
    run = canonical_run(run)
    # a factor equal to the contact default is kept out of the run (one name, one physics json)
    if run.get("rolling_stiffness_factor") == defaults["rolling_stiffness_factor"]:
        run.pop("rolling_stiffness_factor", None)
    # the paper's control is every run's unless named: kept out too (the runs made before the
    # setting existed keep their physics json, hence their results)
    if run.get("stress_control") == "mean_pressure":
        run.pop("stress_control")
    run["numerics_tag"] = numerics_tag(run, defaults)
    return run


def run_identity(run: dict) -> dict:
    """A run's settings without the permission flag: the same physics is the same run."""
    return {k: v for k, v in run.items() if k != "unvalidated_numerics"}


def resolve_hss_run(config: dict, index: int) -> dict:
    """The full parameter set of ``hss.runs[index]`` (defaults, then the run's overrides)."""
    return merge_run(config, config["hss"]["runs"][index])


class RecommendationPending(LookupError):
    """A study with ``settings: recommended`` asked for its runs before recommended.yaml exists."""


def uses_recommended(config: dict, study: str) -> bool:
    return config["studies"][study].get("settings", "explicit") == "recommended"


def recommended_settings(path: str | Path | None) -> dict | None:
    """The ``settings`` of a recommended.yaml (rule convergence), or None if there is none yet."""
    if path is None or not Path(path).exists():
        return None
    return dict(read_yaml(path)["settings"])


def study_runs(config: dict, study: str, recommended: dict | None = None) -> list[dict]:
    """Runs of ``studies.<study>``: its base overrides, then the cartesian product of its axes.

    A study with ``settings: recommended`` starts from ``recommended`` (the settings of
    recommended.yaml) instead of hss.defaults alone; without them it raises RecommendationPending.
    """
    spec = config["studies"][study]
    first: dict = {}
    if uses_recommended(config, study):
        if recommended is None:
            raise RecommendationPending(f"study '{study}' uses the recommended settings: run the convergence stage first")
        first = recommended
    combos: list[list[dict]] = [[]]
    for axis in spec.get("vary", []):
        combos = [c + [point] for c in combos for point in axis]
    return [merge_run(config, first, spec.get("base", {}), *c) for c in combos]


def calibration_run(config: dict, mu: float, mu_r: float, youngs_modulus: float | None = None,
                    seed: int | None = None) -> dict:
    """The run of the calibration at (mu, mu_r): hss.defaults, the calibration's base (its
    numerics, rolling law, pressure), then the pair (and another E, for the E report; another
    packing, for the verification)."""
    pair = {"sliding_friction": float(mu), "rolling_friction": float(mu_r)}
    if youngs_modulus is not None:
        pair["youngs_modulus_Pa"] = float(youngs_modulus)
    if seed is not None:
        pair["seed"] = int(seed)
    return merge_run(config, config["calibration"]["base"], pair)


def replica_runs(config: dict) -> dict[tuple[float, float], list[dict]]:
    """(mu, mu_r) -> the runs of replicas.pairs on the calibration's base, one per replicas.seeds
    (each seed a new packing; the base's own seed gives the run the calibration and sweep share)."""
    spec = config.get("replicas") or {}
    if not spec:
        return {}
    if not config.get("calibration"):
        raise ConfigError("config key 'replicas': the replicas run on the calibration's base; give a 'calibration' section")
    return {(float(mu), float(mu_r)): [merge_run(config, config["calibration"]["base"],
                                                 {"sliding_friction": float(mu), "rolling_friction": float(mu_r),
                                                  "seed": int(seed)}) for seed in spec["seeds"]]
            for mu, mu_r in spec["pairs"]}


def sweep_runs(config: dict) -> list[dict]:
    """The sweep's grid on the calibration's base (the same numerics, so the grid's answer and
    the sequential design's can be compared run for run)."""
    sweep = config.get("sweep") or {}
    return [calibration_run(config, mu, mu_r) for mu in sweep.get("mu", []) for mu_r in sweep.get("mu_r", [])]



# ---------------------------------------------------------------------------------------------
# Run names: results/<profile>/hss/<name>/run.nc, e.g.
#   plugin-epsd_mu0.25_mur0.2_eta0.3_E2.5e8_N4000_I1e-3
# ---------------------------------------------------------------------------------------------

_NUMBER = r"[0-9.]+(?:e-?[0-9]+)?"
RUN_NAME_PATTERN = (
    r"(?P<engine>native|plugin)-(?P<model>none|sds|cdt|epsd|epsd2)"
    rf"_mu(?P<mu>{_NUMBER})_mur(?P<mur>{_NUMBER})_eta(?P<eta>{_NUMBER})"
    rf"_E(?P<E>{_NUMBER})_N(?P<N>[0-9]+)_I(?P<I>{_NUMBER})"
    r"(?:__(?P<tag>[A-Za-z0-9.-]+(?:_[A-Za-z0-9.-]+)*))?"
)
_RUN_NAME_RE = re.compile(rf"^{RUN_NAME_PATTERN}$")


def format_number(x: float) -> str:
    """Compact, exact-enough (4 significant digits) and filename-safe: 2.5e8, 0.003 -> 3e-3, 0.25."""
    if x == 0:
        return "0"
    exponent = math.floor(math.log10(abs(x)))
    if -2 <= exponent <= 3:
        return f"{x:.4g}"
    mantissa = f"{x / 10**exponent:.4g}"
    return f"{mantissa}e{exponent}"


def hss_run_name(run: dict) -> str:
    """Name of an HSS run from its physics: contact law, friction, E, N, inertial number."""
    return (
        f"{run['engine']}-{run['rolling_model']}"
        f"_mu{format_number(run['sliding_friction'])}_mur{format_number(run['rolling_friction'])}"
        f"_eta{format_number(run['rolling_damping_eta_r'])}"
        f"_E{format_number(run['youngs_modulus_Pa'])}_N{int(run['particles'])}"
        f"_I{format_number(run['inertial_number'])}"
        + (f"__{run['numerics_tag']}" if run.get("numerics_tag") else "")
    )


def parse_hss_run_name(name: str) -> dict:
    """Inverse of :func:`hss_run_name`."""
    m = _RUN_NAME_RE.match(name)
    if not m:
        raise ConfigError(f"'{name}' is not an HSS run name (expected {RUN_NAME_PATTERN})")
    return {
        "engine": m["engine"],
        "rolling_model": m["model"],
        "rolling_damping_eta_r": float(m["eta"]),
        "sliding_friction": float(m["mu"]),
        "rolling_friction": float(m["mur"]),
        "youngs_modulus_Pa": float(m["E"]),
        "particles": int(m["N"]),
        "inertial_number": float(m["I"]),
        "numerics_tag": m["tag"] or "",
    }


def hss_runs_by_name(config: dict, recommended: dict | None = None) -> dict[str, dict]:
    """All HSS runs (hss.runs and every study's) keyed by name; the same name twice must mean
    the same settings (studies share runs that way). Studies on the recommended settings are
    included only once those are known (``recommended``)."""
    runs: dict[str, dict] = {}
    sources = [(f"hss.runs[{i}]", resolve_hss_run(config, i)) for i in range(len(config["hss"]["runs"]))]
    for study in config.get("studies", {}):
        if uses_recommended(config, study) and recommended is None:
            continue
        sources += [(f"studies.{study}", r) for r in study_runs(config, study, recommended)]
    if config.get("calibration"):
        sources += [("sweep", r) for r in sweep_runs(config)]
    sources += [("replicas", r) for runs in replica_runs(config).values() for r in runs]
    for where, run in sources:
        name = hss_run_name(run)
        run = run_identity(run)
        if name in runs and runs[name] != run:
            raise ConfigError(f"{where}: run '{name}' already exists with other settings (seed, strain, ...)")
        runs[name] = run
    return runs


def network_runs(config: dict) -> list[dict]:
    """The runs of networks.runs (each resolved like an item of hss.runs); each must be a run of
    the config (hss.runs, a study or the sweep), since its network is a continuation of it."""
    runs = [merge_run(config, r) for r in (config.get("networks") or {}).get("runs", [])]
    if runs:
        known = hss_runs_by_name(config)
        for k, run in enumerate(runs):
            if hss_run_name(run) not in known:
                raise ConfigError(f"networks.runs[{k}]: run '{hss_run_name(run)}' is not a run of hss.runs, "
                                  "a study or the sweep (its contact network continues that run)")
    return runs


def study_run_names(config: dict, study: str, recommended: dict | None = None) -> list[str]:
    return sorted({hss_run_name(r) for r in study_runs(config, study, recommended)})


def find_hss_run(config: dict, name: str, recommended: dict | None = None) -> tuple[str, dict]:
    """(canonical name, run) for ``name``, accepting a non-canonical spelling of a mu_r = 0 run."""
    runs = hss_runs_by_name(config, recommended)
    if name in runs:
        return name, runs[name]
    parsed = parse_hss_run_name(name)
    if parsed["rolling_friction"] == 0:
        canonical = hss_run_name(canonical_run({**next(iter(runs.values()), {}), **parsed}))
        if canonical in runs:
            return canonical, runs[canonical]
    raise UnknownNameError(f"no HSS run named {name} in the config (known: {sorted(runs)})")


# The same pattern without named groups (Snakemake wildcard constraints use their own groups).
RUN_NAME_WILDCARD = re.sub(r"\(\?P<\w+>", "(?:", RUN_NAME_PATTERN)
