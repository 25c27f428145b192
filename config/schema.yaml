$schema: "https://json-schema.org/draft/2020-12/schema"
title: shearcal configuration
description: >
  Every physics knob of the pipeline. SI units; the unit is in each key's name or description.
  Validated by the Snakefile (shearcal.config.load_config) before any LAMMPS run.
type: object
additionalProperties: false
required: [profile, material, contact, hss, runner]
properties:
  profile:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    maxLength: 64
    description: >
      Name of the profile: names the results folder results/<profile>/ (shipped: default,
      smoke, paper; a user's overlay names its own). Letters, digits, '_', '.', '-'; at most
      64 characters (it is a folder name, and the runs' paths below it must stay under the OS's limits).

  material:
    type: object
    additionalProperties: false
    description: Particle material (paper Table 2, glass beads).
    required: [youngs_modulus_Pa, poisson_ratio, restitution, density_kg_m3, diameter_m]
    properties:
      youngs_modulus_Pa: {type: number, exclusiveMinimum: 0, maximum: 1.0e+13, description: "Young's modulus E [Pa], > 0 and <= 1e13 (diamond: 1.2e12)"}
      poisson_ratio: {type: number, exclusiveMinimum: -1, exclusiveMaximum: 0.5, description: "Poisson's ratio nu [1], in (-1, 0.5)"}
      restitution: {type: number, exclusiveMinimum: 0, maximum: 1, description: "normal coefficient of restitution e [1], in (0, 1]"}
      density_kg_m3: {type: number, exclusiveMinimum: 0, maximum: 1.0e+5, description: "particle density rho [kg/m3], > 0 and <= 1e5 (osmium: 2.26e4)"}
      diameter_m: {type: number, exclusiveMinimum: 0, maximum: 10.0, description: "particle diameter d_p [m], > 0 and <= 10 (monodisperse)"}

  contact:
    type: object
    additionalProperties: false
    required: []
    properties:
      rolling_stiffness_factor:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: "multiplier on the EPSD rolling stiffness k_r (eq 19) [1], > 0 (convergence knob)"
      tangential_damping:
        type: string
        enum: [paper, none]
        default: paper
        description: "paper = 2 sqrt(5/6) beta sqrt(S_t m*) (eq 8); none = elastic tangential spring only"
      twisting:
        type: string
        enum: [none]
        default: none
        description: twisting resistance (the paper has none)

  hss:
    type: object
    additionalProperties: false
    description: Homogeneous simple shear (Lees-Edwards, constant mean pressure), paper section 4.1.
    required: [defaults, runs]
    properties:
      defaults: {$ref: "#/$defs/hss_run"}
      runs:
        type: array
        minItems: 1
        description: HSS runs built by rule all; each item overrides any key of hss.defaults.
        items: {$ref: "#/$defs/hss_run_override"}

  studies:
    type: object
    default: {}
    description: >
      Named HSS studies (convergence, rolling models, sweeps). Each study's runs are its base
      overrides (on hss.defaults) combined with every point of every axis in vary (cartesian
      product); runs with the same physics are shared between studies.
    additionalProperties:
      type: object
      additionalProperties: false
      required: [vary]
      properties:
        kind:
          type: string
          enum: [table, stability]
          default: table
          description: "table: summary beside the paper; stability: classify ok/drifting/unstable, map figure"
        settings:
          type: string
          enum: [explicit, recommended]
          default: explicit
          description: >
            recommended: the numerics (N, I, E, dt fraction, strain) come from the convergence
            stage's recommended.yaml, under the study's base and vary; explicit: hss.defaults
        compare_with:
          type: string
          enum: [none, table3_shear_rate, table4_particle_number, table5_youngs_modulus, table7_rolling_models]
          default: none
          description: the paper's table this study is set beside (data/reference/angus2020_tables.yaml)
        base: {$ref: "#/$defs/hss_run_override"}
        vary:
          type: array
          description: axes; each axis is a list of overrides (one per point)
          items:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/hss_run_override"}

  convergence:
    type: object
    additionalProperties: false
    description: Speed/accuracy trade (rule convergence), from the studies named per knob.
    default: {}
    properties:
      tolerance_mu_star:
        type: number
        exclusiveMinimum: 0
        default: 0.01
        description: "largest acceptable predicted error of mu* [1] for recommended.yaml"
      knobs:
        type: object
        default: {}
        description: "knob -> {study, reference}: the study varying it and its most accurate setting"
        additionalProperties: false
        properties:
          inertial_number: {$ref: "#/$defs/knob"}
          particles: {$ref: "#/$defs/knob"}
          youngs_modulus_Pa: {$ref: "#/$defs/knob"}
          timestep_fraction: {$ref: "#/$defs/knob"}
          rolling_stiffness_factor: {$ref: "#/$defs/knob"}

  calibration:
    type: object
    additionalProperties: false
    description: >
      Calibration of (mu, mu_r) against a shear-cell measurement (rule calibration, target
      calibrate): a Gaussian-process emulator of HSS mu*, a posterior with the sliding test as
      the prior on mu, and a sequential design that adds runs until the emulator's part of
      mu_r's uncertainty is below target_sd_mu_r.
    required: [material, experiment, sliding, base, numerics_source, numerics_predicted_mu_star_error]
    properties:
      material: {type: string, pattern: "^[A-Za-z0-9_.-]+$", description: "material name (data/experimental/<material>/)"}
      experiment:
        type: object
        additionalProperties: false
        description: "the shear cell's bulk friction: a file (bulk_friction_mu_star, _pm) or the numbers"
        properties:
          file: {type: string, description: "YAML with bulk_friction_mu_star and bulk_friction_mu_star_pm (repo-relative)"}
          yield_locus_file: {type: string, description: "an FT4 yield-locus CSV (data/experimental/README.md): mu*_exp is its pre-shear's steady tau_pre/sigma_pre"}
          pre_shear_stress_Pa: {type: number, exclusiveMinimum: 0, description: "which pre-shear of yield_locus_file [Pa] (needed when it holds several)"}
          mu_star: {type: number, description: "mu*_exp [1] (instead of file)"}
          mu_star_pm: {type: number, description: "its +- [1] (instead of file)"}
      sliding:
        type: object
        additionalProperties: false
        description: "the prior on mu: a sliding-test CSV (weight_N, mu, mu_pm) or the numbers"
        properties:
          file: {type: string, description: "sliding-test CSV (repo-relative)"}
          mu: {type: number, description: "sliding friction [1] (instead of file)"}
          mu_pm: {type: number, description: "its SD [1] (instead of file)"}
      bulk_friction:
        type: string
        enum: [tau_over_sigma_zz, tau_over_P]
        default: tau_over_sigma_zz
        description: >
          the HSS observable set against mu*_exp: tau_xz/sigma_zz matches the FT4's definition
          (torque-derived shear stress over the normal stress on the shear plane, eqs 1-2);
          tau_over_P is the paper's eq 28. The other one's mu_r is reported beside.
      base: {$ref: "#/$defs/hss_run_override"}
      numerics_source: {type: string, description: "where the numerics in base come from (a measured recommendation)"}
      numerics_predicted_mu_star_error:
        type: number
        minimum: 0
        maximum: 1
        description: "the predicted |mu* error| of those numerics [1] (enters the budget as 'numerics')"
      mu_range:
        type: array
        items: {type: number, minimum: 0, maximum: 10}
        minItems: 2
        maxItems: 2
        default: [0.05, 0.45]
        description: "swept sliding friction [lo, hi] [1]"
      mu_r_range:
        type: array
        items: {type: number, minimum: 0, maximum: 1}
        minItems: 2
        maxItems: 2
        default: [0.0, 0.25]
        description: "swept rolling friction [lo, hi] [1] (the flat prior's support)"
      reachable_mu_star:
        type: array
        items: {type: number, minimum: 0, maximum: 1.5}
        minItems: 2
        maxItems: 2
        default: [0.08, 0.75]
        description: >
          [lo, hi] of the mu* [1] the box's runs can reach, checked against mu*_exp before the
          design runs: monodisperse spheres in quasi-static simple shear read mu* ~0.1 without
          friction (mu = 0) and stay below ~0.7 even with strong rolling resistance (shearcal.core.config
          REACHABLE_MU_STAR_NOTE). Widen it only for a box known to reach further
      initial_runs: {type: integer, minimum: 3, maximum: 100, default: 6, description: "space-filling runs of iteration 0"}
      batch: {type: integer, minimum: 1, maximum: 32, default: 2, description: "runs added per iteration"}
      max_runs: {type: integer, minimum: 3, maximum: 1000, default: 16, description: "run budget of the design"}
      max_iterations: {type: integer, minimum: 1, maximum: 100, default: 12, description: "iteration budget of the design"}
      target_sd_mu_r:
        type: number
        exclusiveMinimum: 0
        default: 0.005
        description: "stop once the emulator's SD of the calibrated mu_r is at most this [1]"
      seed: {type: integer, minimum: 0, default: 7, description: "seed of the space-filling start and the emulator fit"}
      verification_seeds:
        type: array
        uniqueItems: true
        items: {type: integer, minimum: 1, maximum: 900000000}
        default: []
        description: >
          insertion seeds [1] of the verification runs: the calibrated pair run once per seed (new
          packings) on the calibration's base, their mu* beside mu*_exp and beside the emulator's
          prediction there (rule calibration_verification, target calibrate; none: not run)
      sheared_solid_fraction:
        type: [object, "null"]
        additionalProperties: false
        default: null
        description: >
          a second measurement (issue 27.3; null: none): the bed's solid fraction in the
          pre-shear's steady state (its bulk density there over the particle density), compared
          with the HSS run's steady solid fraction on the same stress. Not the FT4's conditioned
          bulk density: that is a loose bed before any normal stress, another protocol. It enters
          calibration.md's joint posterior beside mu*_exp and the sliding test
        required: [value, pm, source]
        properties:
          value: {type: number, minimum: 0.3, exclusiveMaximum: 0.7405, description: "solid fraction [1] (a sphere packing: below pi/sqrt(18) = 0.7405)"}
          pm: {type: number, exclusiveMinimum: 0, maximum: 0.1, description: "its +- (an SD) [1]"}
          source: {type: string, minLength: 1, description: "where the value comes from (instrument, protocol, or why it is made up)"}
      coverage:
        type: [object, "null"]
        additionalProperties: false
        default: null
        description: >
          how often the calibration's stated mu_r intervals hold the truth (rule
          calibration_coverage, in all; null: not run): this profile's design and inversion in
          closed loops on an analytic surrogate of the runs (shearcal.calibration.coverage), with
          hidden pairs across the box, the material's experiment +- and sliding-test SD drawn
          anew in each loop; no LAMMPS run
        required: [replications]
        properties:
          replications: {type: integer, minimum: 1, maximum: 1000, description: "closed loops per hidden pair, sliding-test case and scatter factor [1]"}
          scatter_factors:
            type: array
            items: {type: number, minimum: 0.1, maximum: 10}
            minItems: 1
            uniqueItems: true
            default: [1.0]
            description: "runs scatter by factor x their stated SE [1] (1: the SE is right; the replicas stage measures it)"
          seed: {type: integer, minimum: 0, default: 0, description: "seed of the loops' experiment, sliding-test and run draws"}
          solid_fraction_pm:
            type: [number, "null"]
            exclusiveMinimum: 0
            maximum: 0.1
            default: null
            description: "also a measured sheared solid fraction with this +- [1], and the joint posterior's coverage (null: not)"
      report_E:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1.0e+13}
        default: []
        description: >
          other Young's moduli [Pa] to report the calibrated mu_r at (three runs each around the
          calibrated pair, at the sliding test's mu): what softening the particles costs, since a
          calibrated mu_r belongs to the E it was calibrated at (EPSD's k_r follows k_n)

  sweep:
    type: object
    additionalProperties: false
    description: >
      The (mu, mu_r) grid (rule sweep, paper Fig. 7) on the calibration's base, so that its
      answer is the sequential design's reference; shares runs with the studies where they agree.
    properties:
      mu: {type: array, items: {type: number, minimum: 0, maximum: 10}, uniqueItems: true, default: [], description: "sliding frictions [1], each once"}
      mu_r: {type: array, items: {type: number, minimum: 0, maximum: 1}, uniqueItems: true, default: [], description: "rolling frictions [1], each once"}


  replicas:
    type: object
    additionalProperties: false
    description: >
      Is a run's stated standard error its scatter? (rule replicas, target replicas; not in
      all.) Each pair runs on the calibration's base once per seed, each seed a new packing; the
      SD of the runs' means is set against their stated SE, and against the SEs other estimators
      give from the same series. Seeds far apart: LAMMPS's Park-Miller generator starts nearby
      seeds on nearby numbers, so neighbouring seeds insert nearly the same packing.
    properties:
      pairs:
        type: array
        minItems: 1
        default: [[0.25, 0.0], [0.22, 0.26], [0.45, 0.10]]
        description: "(mu, mu_r) pairs [1], each [sliding friction, rolling friction]"
        items: {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: 0, maximum: 10}}
      seeds:
        type: array
        minItems: 3
        uniqueItems: true
        default: [4242, 10007, 20011, 30011, 40009, 50021, 60013, 70001]
        description: "insertion seeds [1], one replica each (at least 3: an SD needs 2 degrees of freedom)"
        items: {type: integer, minimum: 1, maximum: 900000000}

  shear_test:
    type: object
    additionalProperties: false
    description: >
      The FT4 shear test as the instrument runs it, in HSS (issue 28; rule shear_test_locus,
      target shear_test): per (mu, mu_r) pair and pre-shear stress, a pre-shear under
      normal-stress control to steady state (an HSS run of its own), then from its end restart
      one shear point per normal stress: stop, unload sigma_zz to sigma_n, shear from rest and
      take the peak shear stress; the points' Mohr-Coulomb yield locus (slope, c, UYS, MPS, FFc).
    required: [pairs, pre_shear_stresses_Pa, normal_stress_fractions]
    properties:
      base:
        $ref: "#/$defs/hss_run_override"
        description: "the pre-shear's HSS settings over hss.defaults (its pressure_Pa and stress_control are set here)"
      pairs:
        type: array
        minItems: 1
        description: "(mu, mu_r) pairs [1], each [sliding friction, rolling friction]"
        items: {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: 0, maximum: 10}}
      seeds:
        type: array
        minItems: 1
        uniqueItems: true
        description: >
          insertion seeds [1], one pre-shear packing each (none: hss.defaults' seed). The points of
          one pre-shear share its packing; several seeds are repeated samples: the yield locus
          table pools them and sets the seeds' scatter of the slope beside its fitted SE
        items: {type: integer, minimum: 1, maximum: 900000000}
      pre_shear_stresses_Pa:
        type: array
        minItems: 1
        uniqueItems: true
        description: "pre-shear (consolidation) normal stresses sigma_pre [Pa] (the FT4 standard test: 3, 6, 9 or 15 kPa)"
        items: {type: number, exclusiveMinimum: 0, maximum: 1.0e+7}
      normal_stress_fractions:
        type: array
        minItems: 3
        uniqueItems: true
        description: >
          the shear points' normal stresses sigma_n / sigma_pre [1], each in (0, 1): at least three
          (a line through two points has no uncertainty). The FT4's 9 kPa test: 7, 6, 5, 4, 3 kPa
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      point_control:
        enum: [constant_height, normal_stress]
        default: normal_stress
        description: >
          how a shear point shears: normal_stress (sigma_zz held at sigma_n, a Jenike/Schulze
          tester's constant load) or constant_height (the FT4: the head's axial position held, as
          the paper's section 2.2 describes). In a periodic HSS box constant height is constant
          volume: the over-consolidated bed cannot dilate and sigma_zz climbs far past sigma_n
          before tau peaks, so HSS's default is normal_stress
      point_gain:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 10.0
        description: >
          gain of the normal-stress control during a shear point, in units of the shear rate [1]
          (hss pressure_gain is the steady run's): the shear from rest dilates the bed at once, and
          the steady run's gain lets sigma_zz overshoot sigma_n; the default holds it at its peak
          within the band tests/test_shear_test.py checks on the smoke bed
      point_strain:
        type: number
        exclusiveMinimum: 0
        maximum: 5
        default: 0.3
        description: >
          shear strain of a shear point [1]: a peak must come before it (else the point says no
          peak; each point.nc records its peak_strain)
      point_output_strain:
        type: number
        exclusiveMinimum: 0
        maximum: 0.01
        default: 0.001
        description: >
          strain between a shear point's rows [1]: finer than a steady run's (hss
          output_interval_strain), since the peak comes early in the point's shear and its window
          must hold enough rows to smooth the start-up transient
      peak_window_strain:
        type: number
        exclusiveMinimum: 0
        default: 0.02
        description: "strain window of the running mean whose maximum is the peak [1]"
      unload_tolerance:
        type: number
        exclusiveMinimum: 0
        maximum: 0.2
        default: 0.02
        description: "|sigma_zz/sigma_n - 1| at which the unloading stops and the shear point starts [1]"
      calibrated_pair:
        type: object
        additionalProperties: false
        required: [mu_r_offsets]
        description: >
          the shear test at the calibrated pair (needs a calibration section; rule
          calibration_locus, target shear_test): the calibrated pair at every pre-shear stress
          and at the calibration's pressure, and rolling frictions either side at the
          calibration's pressure, each with every seed; mu_r calibrated on the locus slope beside
          mu_r calibrated on the pre-shear's steady ratio, from the same runs
        properties:
          mu_r_offsets:
            type: array
            minItems: 1
            uniqueItems: true
            description: >
              rolling frictions beside the calibrated one, as offsets from it [1] (snapped into the
              calibration's mu_r_range): the line of each reading against mu_r needs two
            items: {type: number, minimum: -1, maximum: 1, not: {const: 0}}

  networks:
    type: object
    additionalProperties: false
    default: {}
    description: >
      HSS force networks (paper Figs. 8-9, rule network_contacts and networks): each run of
      networks.runs is continued from its end restart with contact dumps; the run itself is
      untouched. An empty runs list leaves the stage out (the report says "not run").
    properties:
      runs:
        type: array
        default: []
        description: >
          runs whose contact network is analysed: overrides of hss.defaults, like the items of
          hss.runs; each must name a run of hss.runs or of a study (the run must exist to be continued)
        items: {$ref: "#/$defs/hss_run_override"}
      strain:
        type: number
        exclusiveMinimum: 0
        maximum: 20
        default: 0.5
        description: "shear strain of the continuation that is dumped [1], in (0, 20]"
      snapshots:
        type: integer
        minimum: 1
        maximum: 1000
        default: 50
        description: "contact snapshots spread evenly over the continuation [1] (the paper: 150 time steps, > 1e6 contacts)"
      force_bins:
        type: integer
        minimum: 2
        maximum: 500
        default: 30
        description: "logarithmic bins of the contact-force PDF |F|/<F> (Fig. 9) [1]"
      force_range:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1000}
        minItems: 2
        maxItems: 2
        default: [1.0e-3, 10.0]
        description: "|F|/<F> range of the force-PDF bins [1], positive, ascending"
      angle_bins:
        type: integer
        minimum: 4
        maximum: 720
        default: 72
        description: "bins of the branch-angle PDF over [-pi, pi] (Fig. 8) [1]; even (a contact counts in both directions)"

  report:
    type: object
    additionalProperties: false
    default: {}
    description: >
      The reproduction report (rule report): the paper's Tables 3-8 and Figs. 7-13 beside ours,
      and the snapshots in docs/measured/ (rule snapshots). Which items are run follows from the
      config (a study with compare_with, a non-empty sweep, networks.runs, an ft4 or
      wall_friction section once those stages exist); the others read "not run".
    properties:
      verdict_z:
        type: object
        additionalProperties: false
        default: {}
        description: >
          the report's one verdict rule (shearcal.report.verdict): z = (ours - paper) /
          sqrt(SE_ours^2 + pm_paper^2); a cell agrees at |z| <= agrees, is in tension at
          |z| <= tension, disagrees beyond [1]
        properties:
          agrees: {type: number, exclusiveMinimum: 0, maximum: 10, default: 2.0,
                   description: "largest |z| that agrees [1] (below tension)"}
          tension: {type: number, exclusiveMinimum: 0, maximum: 10, default: 3.0,
                    description: "largest |z| in tension; beyond it a cell disagrees [1]"}
      observable:
        enum: [mu_star, mu_star_zz]
        default: mu_star_zz
        description: >
          the one observable the report judges per paper number: mu_star_zz = tau/sigma_zz (what
          the paper's HSS numbers measurably are: the stress_control study) or mu_star = tau/P
          (the paper's eq 28 as written); the other is shown beside, not judged
      verdict_sigma:
        not: {}
        description: >
          removed (issue 29): the report has one verdict rule on z; set report.verdict_z
          (agrees, tension) instead
      budget_wall_hours:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 100000
        default: null
        description: >
          what the profile's `snakemake all` may take on its reference machine [h], set against
          the LAMMPS jobs' summed wall time in the cost ledger (report/cost.md): the elapsed time
          when each job takes every core (the default profile's 2 ranks on 2 cores); null: no
          budget (a cluster profile)
      snapshot_files:
        type: object
        default: {}
        description: >
          name -> path under results/<profile>/: rule snapshots (make snapshots) copies each to
          docs/measured/<profile>_<name>, stamped with the commit, the profile and the config hash
          and listed in docs/measured/<profile>_MANIFEST.md
        additionalProperties: {type: string, pattern: "^[A-Za-z0-9_][A-Za-z0-9_./-]*$"}
        propertyNames: {pattern: "^[A-Za-z0-9_][A-Za-z0-9_.-]*$"}
      snapshot_only:
        type: array
        default: []
        items: {type: string}
        description: >
          names of snapshot_files that rule snapshots copies this time (empty: all), e.g. the
          files of the stages that have run (make snapshots ONLY="ft4_table6.md ..."); the
          manifest keeps the lines of the others. Display only: reruns nothing

  ft4:
    type: object
    additionalProperties: false
    description: >
      The FT4 shear cell (rule ft4_run per run, ft4_table for Table 6 and Figs. 9-12): bladed
      head of spheres, smooth cup and base walls, consolidation then shear. Absent: the stage
      is left out (the report says "not run").
    required: [cells, defaults, runs]
    properties:
      cells:
        type: object
        description: "named cell geometries, every length in particle diameters d_p"
        minProperties: 1
        propertyNames: {pattern: "^[a-z0-9]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [cup_radius_dp, blade_tip_radius_dp, blade_root_radius_dp, blade_height_dp, blade_count,
                     head_particle_diameter_dp, head_particle_spacing_dp, bed_height_dp]
          properties: &ft4_cell_props
            cup_radius_dp: {type: number, minimum: 3, maximum: 500, description: "cup radius R_e [d_p] (paper: 50)"}
            blade_tip_radius_dp: {type: number, minimum: 2, maximum: 500, description: "blade tip radius R_c [d_p] (paper: 48)"}
            blade_root_radius_dp: {type: number, minimum: 0, maximum: 500, description: "blade root radius R_i [d_p] (paper: 6)"}
            blade_height_dp: {type: number, minimum: 0.5, maximum: 200, description: "blade span below the head disc [d_p]"}
            blade_count: {type: integer, minimum: 1, maximum: 72, description: "radial blades [1] (paper: 18)"}
            head_particle_diameter_dp: {type: number, minimum: 0.2, maximum: 2, description: "head sphere diameter [d_p]"}
            head_particle_spacing_dp: {type: number, minimum: 0.1, maximum: 2, description: "head sphere spacing [d_p], at most their diameter"}
            bed_height_dp: {type: number, minimum: 5, maximum: 1000, description: "loose fill height up to the head disc [d_p]"}
      defaults: {$ref: "#/$defs/ft4_run"}
      runs:
        type: array
        minItems: 1
        description: "runs: overrides of ft4.defaults (a tag tells apart runs whose physics names agree)"
        items: {$ref: "#/$defs/ft4_run_override"}
      table_pairs:
        type: array
        default: []
        description: "(mu, mu_r) pairs of Table 6, each read from its run at every ft4 default (which ft4.runs must list)"
        items: {type: array, items: {type: number, minimum: 0, maximum: 10}, minItems: 2, maxItems: 2}
      table_extra_seeds:
        type: array
        default: []
        description: >
          fill seeds beyond ft4.defaults.seed: each adds a run of every Table 6 pair on a bed of
          its own (tag seed<seed>); a row is then the mean over its fills, its SE from their scatter
        items: {type: integer, minimum: 0}
        uniqueItems: true
      cell_size_study_dp:
        type: array
        default: []
        description: >
          coarse-graining cell sizes [d_p] of the local method's cell-size study (rule ft4_cell_size,
          paper section 5.3: 7, 5.1, 3.9, 3.2) on Table 6's runs, from their snapshots (no new
          simulation); empty: no study
        items: {type: number, minimum: 0.5, maximum: 20}

  wall_friction:
    type: object
    additionalProperties: false
    description: >
      The wall-friction study on the FT4 cell (issue 13; paper A.2, Table 8, Fig. 13): one FT4
      run (rule ft4_run, named and shared like ft4.runs) per loading scheme and cup wall friction
      mu_w at one (mu, mu_r), gathered by rule wall_friction_table. Needs the ft4 section. Absent:
      the stage is left out (the report says "not run").
    required: [pair, mu_w, loadings]
    properties:
      pair:
        type: array
        items: {type: number, minimum: 0, maximum: 10}
        minItems: 2
        maxItems: 2
        description: "(mu, mu_r) of every run [1] (paper: (0.45, 0.15))"
      mu_w:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0, maximum: 10}
        description: "cup (and base) wall friction during shear [1], one run per value (paper: 0.05, 0.10, 0.15, 0.20)"
      loadings:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [paper, instrument]}
        description: >
          loading schemes, each a run per mu_w: paper (head at a fixed height, base servo, sigma from
          the base force) and instrument (head loaded, free in z). Table 8's mu_star is the paper's
          scheme when listed, else the first
      run_overrides:
        $ref: "#/$defs/ft4_run_override"
        default: {}
        description: "ft4 run keys (over ft4.defaults) for every run of the study, e.g. cell_name; not the pair, loading or mu_w"
      mu_w_uncertainty:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.05
        description: "the +- on mu_w whose effect on the calibrated mu_r is reported [1]"
      calibration_sensitivity:
        type: boolean
        default: true
        description: >
          read the calibration's d mu*/d mu_r (results/<profile>/calibration/calibration.nc, an input:
          the calibration stage runs first) to turn the study's d mu*/d mu_w into a shift of the
          calibrated mu_r. false: the table gives d mu*/d mu_w only

  benchmark:
    type: object
    additionalProperties: false
    default: {}
    description: Engine/layout speed benchmark (rule benchmark_engines).
    properties:
      strain:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: "shear strain timed per case [1] (after the usual compression)"
      repeats:
        type: integer
        minimum: 1
        default: 1
        description: "packings (seeds) per case; the summary gives medians and ranges over them"

  cluster:
    type: object
    additionalProperties: false
    required: [srun_command, atom_steps_per_second_per_task, native_atom_steps_per_second_per_task, ft4_atom_steps_per_second_per_task, start_timeout_s, start_attempts, parallel_efficiency, atoms_per_task, min_tasks,
               max_tasks, runtime_safety_factor, runtime_min_minutes, runtime_max_minutes, setup_chunks,
               mem_mb_per_task, mem_mb_per_atom]
    description: >
      Sizing of the LAMMPS jobs on a cluster (runner.launcher 'srun'): MPI tasks, runtime and
      memory per CPU of each job from its size (shearcal.core.scaleout). Read by the Snakefile's
      resources only: changing it reruns nothing.
    properties:
      srun_command:
        type: string
        minLength: 1
        description: >
          the launcher prefix (words, split like a shell); the runner appends '-n <tasks>' and
          the LAMMPS command line. 'srun --mpi=pmi2': the mpich wheel's ranks find each other
          through SLURM's PMI2 ('--mpi=none' starts <tasks> independent 1-rank runs); a leading
          'env NAME=value' sets the ranks' environment (srun passes it on)
      atom_steps_per_second_per_task:
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e10
        description: >
          measured speed of one MPI rank over a whole HSS job [atom-steps/s] (run.nc
          atom_steps_per_cpu_second of the default profile's runs on this project's 2-core
          machine); runtime estimates divide by it
      native_atom_steps_per_second_per_task:
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e10
        default: 0.95e6
        description: >
          the same for HSS runs of engine 'native' (LAMMPS's pair granular, ~3x slower than the
          plugin in the engine benchmark) [atom-steps/s]; their runtime estimates divide by it
      ft4_atom_steps_per_second_per_task:
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e10
        description: >
          measured speed of one MPI rank in the FT4 cell [atom-steps/s, bed and head spheres]
          (its walls, rigid head and denser contacts make it slower than HSS); FT4 runtime
          estimates divide by it
      start_timeout_s:
        type: number
        minimum: 0
        maximum: 86400
        description: >
          seconds a LAMMPS launched by the cluster launcher may take to print its banner (all
          ranks past MPI_Init) before it is stopped and launched again [s]; 0 = no watch
      start_attempts:
        type: integer
        minimum: 1
        maximum: 100
        description: "launches tried when the start-up hangs (cluster.start_timeout_s) [1]"
      parallel_efficiency:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        description: >
          speed of <tasks> ranks over <tasks> x one rank's [1]; measured 0.90 at 2 ranks
          (same file: 1.801 scaling); more ranks lose more to ghost exchange
      atoms_per_task:
        type: integer
        minimum: 50
        maximum: 10000000
        description: "particles per MPI task the sizing aims at: tasks = ceil(N / atoms_per_task), clipped [particles]"
      min_tasks:
        type: integer
        minimum: 2
        maximum: 4096
        description: "fewest MPI tasks of a LAMMPS job (an MPI job needs at least 2) [1]"
      max_tasks:
        type: integer
        minimum: 2
        maximum: 4096
        description: "most MPI tasks of a LAMMPS job [1]"
      runtime_safety_factor:
        type: number
        minimum: 1
        maximum: 100
        description: "requested runtime over the estimate [1] (cluster nodes differ from the measuring machine)"
      runtime_min_minutes:
        type: integer
        minimum: 1
        maximum: 100000
        description: "shortest runtime requested [min] (start-up, compression of a small box)"
      runtime_max_minutes:
        type: integer
        minimum: 1
        maximum: 100000
        description: >
          longest runtime requested [min] (a partition's limit); a run killed at the limit
          resumes from its restart files when resubmitted
      setup_chunks:
        type: number
        minimum: 0
        maximum: 250
        description: >
          compression and settling before the shear, in the run's compression chunks (0.02
          strain-times of steps each; shearcal.hss.setup) [1], added to the shear steps in the
          estimate; the measured count is in config/config.yaml
      mem_mb_per_task:
        type: integer
        minimum: 1
        maximum: 1000000
        description: "memory of one MPI task before its atoms (LAMMPS, Python, MPI buffers) [MB]"
      mem_mb_per_atom:
        type: number
        minimum: 0
        maximum: 1000
        description: "memory per particle, spread over the tasks [MB]"

  runner:
    type: object
    additionalProperties: false
    required: [mpi_ranks]
    properties:
      mpi_ranks:
        type: integer
        minimum: 1
        maximum: 1024
        description: >
          MPI ranks per LAMMPS run with launcher 'local' (threads: of the rule); 2 MPI ranks
          beat OpenMP for pair granular. With launcher 'srun' the ranks come from cluster:
      launcher:
        type: string
        enum: [local, srun]
        default: local
        description: >
          how a LAMMPS run starts its MPI ranks: 'local' = the mpich wheel's mpiexec with
          mpi_ranks ranks on this machine; 'srun' = cluster.srun_command -n <tasks> inside the
          job's SLURM allocation, tasks/runtime/memory sized by cluster: (the SLURM profile
          config/profiles/slurm sets it). Changes how a run is launched, never what it computes
          (no rerun)
      progress_every_s:
        type: number
        exclusiveMinimum: 0
        default: 30
        description: "wall-clock seconds between progress lines in the run log [s]"
      restart_read_timeout_s:
        type: number
        minimum: 1
        maximum: 86400
        default: 60
        description: >
          floor of the restart read bound [s]: a resumed LAMMPS that has not printed its resume
          stage line this long (plus restart_read_timeout_s_per_mb per MB of the file) after its
          banner is killed, and the restart rejected as corrupt (garbage inside can make
          read_restart spin for ever); the run goes on from the next-older restart or afresh.
          How a run is watched, not what it computes (no rerun)
      restart_read_timeout_s_per_mb:
        type: number
        minimum: 0
        maximum: 3600
        default: 10
        description: >
          allowance of the restart read bound per MB of the restart file [s/MB] (intact files
          read at tens of MB/s or more: 10 s/MB is a margin of 100x or more); no rerun
      max_kinetic_to_elastic:
        type: number
        exclusiveMinimum: 0
        default: 1.0e3
        description: >
          instability bound: the run is 'unstable' when the kinetic energy of the velocity
          fluctuation per particle exceeds this multiple of m_p (gamma_dot d_p)^2 (the shear-flow
          scale) during shear [1], or the contact-energy floor below, whichever is larger
      max_kinetic_to_contact_energy:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: >
          floor of the same bound: this multiple of the elastic energy 2/5 F delta of a mean
          contact at P [1] (slow flows, where m_p (gamma_dot d_p)^2 is tiny); the larger applies
      max_overlap_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.05
        description: "instability bound on the largest overlap, as a fraction of d_p [1]"
      pressure_settle_tolerance:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: "compression must bring |P/P_objective - 1| below this before shear starts [1]"

$defs:
  knob:
    type: object
    additionalProperties: false
    required: [study, reference]
    properties:
      study: {type: string, description: name of the study (under studies) that varies this knob}
      also:
        type: object
        additionalProperties: {type: string}
        default: {}
        description: >
          case -> study: the same knob varied under other physics (e.g. rolling resistance);
          a recommendation must meet the tolerance in every case
      reference:
        description: "most accurate setting: min, max or a value"
        oneOf: [{type: string, enum: [min, max]}, {type: number}]
  hss_run_props: &hss_run_props
    engine:
      type: string
      enum: [native, plugin]
      description: >
        contact-law implementation: native = LAMMPS pair_style granular (rolling none|sds);
        plugin = shearcal's granular/paper pair style (rolling none|cdt|epsd|epsd2, the paper's laws)
    rolling_model:
      type: string
      enum: [none, sds, cdt, epsd, epsd2]
      description: >
        rolling resistance: none; sds (native only) = the paper's EPSD (eqs 17-24) mapped onto LAMMPS
        rolling sds with k_r, C_r frozen at the mean contact overlap of the target pressure;
        cdt (eq 37), epsd (eqs 17-24), epsd2 (eqs 38-39): plugin only
    rolling_damping_eta_r:
      type: number
      minimum: 0
      maximum: 1
      description: "EPSD rolling viscous damping ratio eta_r [1] (eq 22), in [0, 1]"
    sliding_friction:
      type: number
      minimum: 0
      maximum: 10
      description: "inter-particle sliding friction mu [1], in [0, 10]"
    rolling_friction:
      type: number
      minimum: 0
      maximum: 1
      description: "rolling friction mu_r [1] (torque cap mu_r r* F_n), in [0, 1]"
    youngs_modulus_Pa:
      type: number
      exclusiveMinimum: 0
      maximum: 1.0e+13
      description: "Young's modulus E [Pa] for this run (overrides material.youngs_modulus_Pa), in (0, 1e13]"
    particles:
      type: integer
      minimum: 100
      maximum: 10000000
      description: >
        particle number N [1], >= 100: smaller periodic boxes are only ~4 d_p wide and the
        contact network wraps onto itself
    pressure_Pa:
      type: number
      exclusiveMinimum: 0
      maximum: 1.0e+9
      description: "objective mean pressure P_objective = Tr(sigma)/3 [Pa] (eq 26), in (0, 1e9]"
    inertial_number:
      type: number
      exclusiveMinimum: 0
      maximum: 1
      description: >
        inertial number I = gamma_dot sqrt(m_p/(d_p P)) (eq 27, with d_p as the paper writes it) [1],
        in (0, 1]; sets the shear rate
    strain:
      type: number
      exclusiveMinimum: 0
      maximum: 1000
      description: "total shear strain gamma = gamma_dot t [1] after compression (paper: 11)"
    steady_strain_min:
      type: number
      minimum: 0
      description: "earliest strain [1] the steady-state detector may accept as the start of steady state"
    output_interval_strain:
      type: number
      exclusiveMinimum: 0
      description: "strain between rows of the time series [1]"
    initial_solid_fraction:
      type: number
      exclusiveMinimum: 0
      maximum: 0.5
      description: "solid fraction of the random gas the particles are inserted into [1], in (0, 0.5]"
    compression_strain_rate:
      type: number
      exclusiveMinimum: 0
      description: "maximum true strain rate of the isotropic compression, in units of the shear rate [1]"
    pressure_gain:
      type: number
      exclusiveMinimum: 0
      description: >
        proportional gain of the pressure controller (fix deform/pressure, normalize/pressure yes),
        in units of the shear rate [1]: dL/dt = L k gamma_dot (1 - P/P_objective)
    stress_control:
      enum: [mean_pressure, normal_stress]
      description: >
        what the controller holds while shearing: mean_pressure (the paper's eq 26: P by isotropic
        dilation) or normal_stress (sigma_zz, the shear plane's normal stress, by z-dilation only:
        a shear cell's servo-controlled head); pressure_Pa is the objective of either
    adaptive_sem_target:
      type: number
      exclusiveMinimum: 0
      description: >
        optional: shear in chunks (adaptive_chunk_strain) from restart files and stop once the
        blocked standard error of mu* over the steady window is <= this [1]; 'strain' is then
        the maximum. Default: absent, i.e. shear exactly 'strain'.
    adaptive_chunk_strain:
      type: number
      exclusiveMinimum: 0
      description: >
        strain per chunk of an adaptive run [1]; default 0.5 (shearcal.run_length.DEFAULT_CHUNK_STRAIN:
        a schema default would enter every run's settings); also the shortest steady window the
        stopping rule accepts
    rolling_stiffness_factor:
      type: number
      exclusiveMinimum: 0
      description: >
        multiplier on the rolling stiffness k_r (EPSD eq 19, EPSD2 eq 39, native sds) for this
        run [1], > 0; default contact.rolling_stiffness_factor (the rolling-stiffness knob)
    timestep_rule:
      type: string
      enum: [t_bc, rayleigh]
      description: "time step reference: t_bc (eq 33 at v0 = gamma_dot d_p) or the Rayleigh time"
    timestep_fraction:
      type: number
      exclusiveMinimum: 0
      maximum: 1
      description: "time step as a fraction of the reference time [1] (paper: 0.02 of t_bc)"
    unvalidated_numerics:
      type: boolean
      description: >
        allow numerics outside the range the convergence studies validated (time step above
        0.5 Rayleigh times, fewer than 250 particles: shearcal.core.config.unvalidated_numerics);
        such runs are marked numerics_validated = 0 in run.nc and every table. Not part of the
        run's name or identity. Default: false (such a run is refused before any simulation); no
        schema default, since it would fill every override and undo a study base's true.
    seed:
      type: integer
      minimum: 1
      maximum: 900000000
      description: random seed of the particle insertion (LAMMPS seeds must be positive)
  hss_run:
    type: object
    additionalProperties: false
    required: [engine, rolling_model, rolling_damping_eta_r, sliding_friction, rolling_friction, particles, pressure_Pa, inertial_number, strain,
               steady_strain_min, output_interval_strain, initial_solid_fraction,
               compression_strain_rate, pressure_gain, timestep_rule, timestep_fraction, seed]
    properties: *hss_run_props
  hss_run_override:
    type: object
    additionalProperties: false
    properties: *hss_run_props
  ft4_run_props: &ft4_run_props
    cell_name: {type: string, pattern: "^[a-z0-9]+$", description: "a key of ft4.cells"}
    cell_overrides:
      type: object
      additionalProperties: false
      properties: *ft4_cell_props
      description: >
        keys of the run's cell (ft4.cells, same units and ranges) changed for this run only (give
        it a tag); the changed cell is checked like a named one (shearcal.ft4.geometry.check_geometry)
    tag: {type: string, pattern: "^[A-Za-z0-9-]+$", description: "appended to the run name (__tag)"}
    loading: {enum: [paper, instrument], description: "paper: head fixed, base servo on the base stress; instrument: on the head stress"}
    engine: {enum: [plugin], description: "the plugin (its per-contact force vectors feed the local method)"}
    rolling_model: {enum: [none, cdt, epsd, epsd2]}
    rolling_damping_eta_r: {type: number, minimum: 0, maximum: 1, description: "eta_r [1]"}
    sliding_friction: {type: number, minimum: 0, maximum: 10, description: "mu [1]"}
    rolling_friction: {type: number, minimum: 0, maximum: 1, description: "mu_r [1]"}
    wall_friction: {type: number, minimum: 0, maximum: 10, description: "cup and base friction during shear mu_w [1]"}
    youngs_modulus_Pa: {type: number, minimum: 1.0e+5, maximum: 1.0e+12, description: "E [Pa] (default: material's)"}
    normal_stress_Pa: {type: number, exclusiveMinimum: 0, maximum: 1.0e+7, description: "normal stress held by the servo [Pa]"}
    inertial_number: {type: number, exclusiveMinimum: 0, maximum: 1, description: "eq. 27 I through eq. 29's shear rate [1]"}
    omega_rpm: {type: [number, "null"], exclusiveMinimum: 0, maximum: 10000, description: "head speed [RPM], instead of inertial_number"}
    shear_band_height_dp: {type: number, exclusiveMinimum: 0, maximum: 100, description: "eq. 29's band height H [d_p]"}
    rotation_deg: {type: number, exclusiveMinimum: 0, maximum: 3600, description: "head rotation simulated [deg]"}
    discard_deg: {type: number, minimum: 0, maximum: 3600, description: "start-up rotation left out [deg], below rotation_deg"}
    snapshots: {type: integer, minimum: 1, maximum: 1000, description: "steady-window snapshots [1]"}
    timestep_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.5, description: "time step over the Rayleigh time [1]"}
    fill_spacing_dp: {type: number, minimum: 1.0, maximum: 2.0, description: "lattice spacing of the loose fill [d_p]"}
    seed: {type: integer, minimum: 1, maximum: 900000000}
    servo_fast_strain_rate: {type: number, exclusiveMinimum: 0, maximum: 1000, description: "base speed while compacting [1/s x bed height]"}
    servo_strain_rate: {type: number, exclusiveMinimum: 0, maximum: 1000, description: "servo gain at full error [1/s x bed height]"}
    consolidate_chunk_steps: {type: integer, minimum: 10, maximum: 10000000}
    consolidate_max_chunks: {type: integer, minimum: 1, maximum: 100000}
    stress_settle_tolerance: {type: number, exclusiveMinimum: 0, maximum: 0.5, description: "|s/sigma - 1| that ends consolidation [1]"}
    settle_speed_m_s: {type: number, exclusiveMinimum: 0, maximum: 10, description: "rms bed speed that ends consolidation [m/s]"}
    settle_damping_time_s: {type: number, exclusiveMinimum: 0, maximum: 1, description: "time constant m/gamma of a viscous drag on the bed while the jammed bed settles, off before the shear [s]"}
    gravity_m_s2: {type: number, minimum: 0, maximum: 100, description: "gravity [m/s^2]"}
    leak_fraction_bound: {type: number, minimum: 0, maximum: 1, description: "bed fraction above the head disc that fails a run [1]"}
    shear_zone_dp: {type: array, items: {type: number, minimum: 0, maximum: 100}, minItems: 2, maxItems: 2, description: "local method's band below the blades [d_p]"}
    coarse_graining_cell_dp: {type: number, minimum: 0.5, maximum: 20, description: "coarse-graining cell size [d_p] (paper: 3.2)"}
    flow_near_depth_dp: {type: array, items: {type: number, minimum: 0, maximum: 100}, minItems: 2, maxItems: 2, description: "flow-state near layer below the blades [d_p]"}
    flow_far_depth_dp: {type: number, minimum: 0, maximum: 1000, description: "flow-state far layer: deeper than this below the blades [d_p]"}
    torque_balance_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1, description: "|head + cup + base torque| / |head torque| that marks a run unstable [1]"}
  ft4_run:
    type: object
    additionalProperties: false
    required: [cell_name, loading, engine, rolling_model, rolling_damping_eta_r, sliding_friction, rolling_friction,
               wall_friction, normal_stress_Pa, inertial_number, shear_band_height_dp, rotation_deg, discard_deg,
               snapshots, timestep_fraction, fill_spacing_dp, seed, servo_fast_strain_rate, servo_strain_rate,
               consolidate_chunk_steps, consolidate_max_chunks, stress_settle_tolerance, settle_speed_m_s,
               settle_damping_time_s, gravity_m_s2, leak_fraction_bound, shear_zone_dp, coarse_graining_cell_dp, flow_near_depth_dp,
               flow_far_depth_dp, torque_balance_tolerance]
    properties: *ft4_run_props
  ft4_run_override:
    type: object
    additionalProperties: false
    properties: *ft4_run_props
