# Smoke profile: an overlay on config/config.yaml (the default profile) with tiny systems, so
# that the whole DAG runs in minutes (CI). Numbers are not physics-grade.
# Overlay rules (shearcal.core.config.merge_layers): mappings merge key by key, lists replace,
# a study or a convergence knob is replaced whole, and null removes a key.
profile: smoke
contact:
  rolling_stiffness_factor: null   # the schema's default (1.0)
hss:
  defaults:
    particles: 300
    inertial_number: 1.0e-2
    strain: 1.5
    steady_strain_min: 0.5
    output_interval_strain: 0.01
  runs:
    # the first run is also the averaging-window knob's long run: >= 1.6 strain of steady window
    - {sliding_friction: 0.25, rolling_friction: 0.0, strain: 2.5}
    - {sliding_friction: 0.25, rolling_friction: 0.2}
    # run length from statistics: chunks of 0.5 strain until SE(mu*) <= 0.01 (max 4 strain)
    - {sliding_friction: 0.25, rolling_friction: 0.0, strain: 4.0, adaptive_sem_target: 0.01}
studies:                        # reduced versions of the paper's Tables 3, 4, 5 and 7
  table3_shear_rate:
    compare_with: table3_shear_rate
    vary:
      - [{inertial_number: 3.0e-3}, {inertial_number: 1.0e-2}, {inertial_number: 3.0e-2}]
  table4_particle_number:
    compare_with: table4_particle_number
    base: {unvalidated_numerics: true}   # N = 200 is below the validated 250
    vary:
      - [{particles: 200}, {particles: 300}, {particles: 500}]
  table5_youngs_modulus:
    compare_with: table5_youngs_modulus
    vary:
      - [{youngs_modulus_Pa: 2.5e7}, {youngs_modulus_Pa: 2.5e8}, {youngs_modulus_Pa: 2.5e9}]
  table5_youngs_modulus_rolling:   # the E knob with rolling resistance (a second case)
    base: {rolling_friction: 0.1}
    vary:
      - [{youngs_modulus_Pa: 2.5e7}, {youngs_modulus_Pa: 2.5e8}, {youngs_modulus_Pa: 2.5e9}]
  rolling_stiffness:
    base: {rolling_friction: 0.1}
    vary:
      - [{rolling_stiffness_factor: 0.1}, {rolling_stiffness_factor: 1.0}, {rolling_stiffness_factor: 10.0}]
  table7_rolling_models:
    compare_with: table7_rolling_models
    vary:
      - [{sliding_friction: 0.25}]
      - [{rolling_friction: 0.0}, {rolling_friction: 0.1}]
      - [{rolling_model: cdt}, {rolling_model: epsd, rolling_damping_eta_r: 0.0},
         {rolling_model: epsd, rolling_damping_eta_r: 0.3}, {rolling_model: epsd2}]
  calibration_preview:          # a later stage on the convergence stage's recommended settings
    settings: recommended
    compare_with: table7_rolling_models
    vary:
      - [{sliding_friction: 0.25}]
      - [{rolling_friction: 0.0}, {rolling_friction: 0.1}]
  stability:                    # deliberately hard cases on a tiny box
    kind: stability
    base: {particles: 200, strain: 1.0, steady_strain_min: 0.3, unvalidated_numerics: true}
    vary:
      - [{timestep_rule: rayleigh, timestep_fraction: 0.05}, {timestep_rule: rayleigh, timestep_fraction: 0.5},
         {timestep_rule: t_bc, timestep_fraction: 0.02}, {timestep_rule: t_bc, timestep_fraction: 0.5},
         {sliding_friction: 1.0}, {rolling_friction: 0.5}, {inertial_number: 0.1}]
  # the default profile's two-control comparison (its table is unit-tested; the shear test's
  # pre-shear is the smoke's normal-stress run)
  stress_control: null
  # the default profile's studies that the smoke profile does not run
  table3_shear_rate_rolling: null
  table4_particle_number_rolling: null
  timestep: null
  timestep_rolling: null
  recommended_check: null
  stability_timestep_E: null
calibration:                    # the loop end to end on tiny systems: start, two iterations
  base: {particles: 300, inertial_number: 1.0e-2, strain: 1.5, timestep_fraction: 0.25,
         rolling_model: epsd, rolling_damping_eta_r: 0.3}
  numerics_source: smoke numerics (not physics-grade)
  numerics_predicted_mu_star_error: 0.03
  mu_range: [0.15, 0.35]
  mu_r_range: [0.0, 0.2]
  initial_runs: 4
  batch: 2
  max_runs: 8
  max_iterations: 3
  report_E: [2.5e+7]
  verification_seeds: [4242]   # one packing: the DAG path (the scatter of several: unit-tested)
  coverage: {replications: 1, scatter_factors: [1.0]}  # 12 closed loops on the surrogate: the rule's path (its statistics: unit-tested)
sweep:                          # a 2 x 2 corner
  mu: [0.15, 0.35]
  mu_r: [0.0, 0.2]
shear_test:                     # one pair, one pre-shear stress, one packing, three shear points
  base: {particles: null, inertial_number: null, strain: 1.5}   # the smoke defaults (null: not the default profile's)
  pairs: [[0.25, 0.0]]
  pre_shear_stresses_Pa: [5000.0]
  normal_stress_fractions: [0.8, 0.6, 0.4]
  seeds: null                   # one packing (hss.defaults' seed): the pooling is unit-tested
  # two rolling frictions, the smallest line; wide, as one 300-sphere packing's SE is: at +0.05 (mu_r 0.195)
  # neither reading's line was 2 SE from flat, and that pre-shear had not settled at 1.5 strain
  calibrated_pair: {mu_r_offsets: [-0.15]}
replicas:                       # one pair, three packings: the stage's path (tested apart, not in all)
  pairs: [[0.25, 0.0]]
  seeds: [4242, 10007, 20011]
networks:                       # the two runs of hss.runs at (0.25, 0) and (0.25, 0.2), short continuations
  runs:
    - {sliding_friction: 0.25, rolling_friction: 0.0, strain: 2.5}
    - {sliding_friction: 0.25, rolling_friction: 0.2}
  strain: 0.2
  snapshots: 5
  angle_bins: 36
wall_friction:                  # two walls on the tiny cell: mu_w = 0 rotates rigidly, 0.3 shears
  pair: [0.25, 0.0]             # ft4.runs' pair: the paper-loaded runs are shared with them
  mu_w: [0.0, 0.3]
benchmark:
  strain: 0.2
  repeats: 1
convergence:
  # the tiny studies' mu* scatter by ~0.01-0.03: at 0.01 nothing passed, the recommendation fell
  # back to every knob's reference, and its two preview runs (N 500, E 2.5 GPa) were half the
  # DAG's wall time; at 0.05 the cheap settings pass and the path that picks them is tested
  tolerance_mu_star: 0.05
  knobs:
    inertial_number: {study: table3_shear_rate, reference: min}
    particles: {study: table4_particle_number, reference: max}
    youngs_modulus_Pa: {study: table5_youngs_modulus, reference: max, also: {rolling: table5_youngs_modulus_rolling}}
    rolling_stiffness_factor: {study: rolling_stiffness, reference: 1.0}
    timestep_fraction: null
runner:
  mpi_ranks: 1
  progress_every_s: 10

report:                         # docs/measured/ holds the default profile's snapshots: none of this profile by default
  snapshot_files: null
  budget_wall_hours: null       # 1-rank jobs run side by side: the summed wall is no elapsed time (CI times the DAG)
ft4:                            # a tiny cell (R_e = 5 d_p): every FT4 output in seconds, not physics-grade
  cells:
    small: null
    tiny:
      cup_radius_dp: 5.0
      blade_tip_radius_dp: 4.0
      blade_root_radius_dp: 0.6
      blade_height_dp: 2.0
      blade_count: 9
      head_particle_diameter_dp: 1.0
      head_particle_spacing_dp: 0.6
      bed_height_dp: 14.0
  defaults:
    cell_name: tiny
    wall_friction: 0.3          # a wall that holds the tiny bed (Table 6's row)
    inertial_number: 1.0e-2
    shear_band_height_dp: 3.0
    rotation_deg: 30.0
    discard_deg: 10.0
    snapshots: 4
    consolidate_chunk_steps: 2000
    shear_zone_dp: [0.0, 2.0]
    coarse_graining_cell_dp: 1.5
    flow_near_depth_dp: [0.5, 2.0]
    flow_far_depth_dp: 4.0
  runs:                         # a wall that holds the bed (mu_w = 0.3) and one that cannot (mu_w = 0)
    - {sliding_friction: 0.25, rolling_friction: 0.0}
    - {sliding_friction: 0.25, rolling_friction: 0.0, wall_friction: 0.0}
  table_pairs: [[0.25, 0.0]]
  cell_size_study_dp: [3.0, 1.5, 1.0]   # 3 d_p: taller than the 2 d_p shear zone (a size with no number)
