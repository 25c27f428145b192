# Default profile: meaningful results on one 2-core machine (see README for measured costs).
# The base of every profile: config/smoke.yaml, config/paper.yaml and a user's own file are
# overlays on it (snakemake --configfile OVERLAY; rules in shearcal.core.config.merge_layers).
profile: default
material:                       # paper Table 2 (glass beads); E from Table 5's chosen value
  youngs_modulus_Pa: 2.5e8
  poisson_ratio: 0.3
  restitution: 0.9
  density_kg_m3: 2500.0
  diameter_m: 5.0e-4
contact:
  rolling_stiffness_factor: 1.0
  tangential_damping: paper
hss:
  defaults:
    engine: plugin              # shearcal granular/paper: the paper's Hertz-Mindlin + EPSD
    rolling_model: epsd
    rolling_damping_eta_r: 0.3
    sliding_friction: 0.25
    rolling_friction: 0.0
    particles: 4000
    pressure_Pa: 5000.0
    inertial_number: 1.0e-3     # eq 27 with d_p; quasi-static (< 1e-3 per the paper)
    strain: 6.0
    steady_strain_min: 1.0
    output_interval_strain: 0.005
    initial_solid_fraction: 0.2
    compression_strain_rate: 2.0
    pressure_gain: 0.3
    stress_control: mean_pressure   # or normal_stress: sigma_zz held by z-dilation (a shear cell's head)
    timestep_rule: rayleigh
    timestep_fraction: 0.25
    seed: 4242
  runs:
    - {sliding_friction: 0.25, rolling_friction: 0.0}
    - {sliding_friction: 0.25, rolling_friction: 0.2}
    # the same two points with LAMMPS's own pair_style granular (EPSD frozen into rolling sds)
    - {engine: native, rolling_model: none, sliding_friction: 0.25, rolling_friction: 0.0}
    - {engine: native, rolling_model: sds, sliding_friction: 0.25, rolling_friction: 0.2}
    # run length from statistics: chunks of 0.5 strain until SE(mu*) <= 0.0025 (tolerance / 4),
    # at most the paper's 11 strain
    - {sliding_friction: 0.25, rolling_friction: 0.0, strain: 11.0, adaptive_sem_target: 0.0025}
# Studies run on a cheaper base (N = 1000, I = 3e-3, 5 strain) whose error against the
# N = 4000, I = 1e-3 runs above is itself measured (issue: convergence, speed/accuracy trade).
studies:
  table3_shear_rate:            # find where the quasi-static regime ends
    compare_with: table3_shear_rate
    base: {particles: 1000, strain: 5.0}
    vary:
      # the two slowest points average a shorter window (the window knob: 0.5 strain after
      # the steady start is within 0.001 at N = 4000); each still has >= 1.5 strain of average
      - [{inertial_number: 1.0e-4, strain: 2.5}, {inertial_number: 3.0e-4, strain: 3.5},
         {inertial_number: 1.0e-3}, {inertial_number: 3.0e-3}, {inertial_number: 1.0e-2},
         {inertial_number: 3.0e-2}, {inertial_number: 1.0e-1}]
  table4_particle_number:       # where periodic boxes start to bias mu*
    compare_with: table4_particle_number
    base: {inertial_number: 3.0e-3, strain: 5.0}
    vary:
      - [{particles: 250}, {particles: 500}, {particles: 1000}, {particles: 2000}, {particles: 4000}]
  table5_youngs_modulus:
    compare_with: table5_youngs_modulus
    base: {particles: 1000, inertial_number: 3.0e-3, strain: 5.0}
    vary:
      - [{youngs_modulus_Pa: 2.5e7}, {youngs_modulus_Pa: 2.5e8}, {youngs_modulus_Pa: 2.5e9}]
  # the same knobs with rolling resistance (EPSD, mu_r = 0.2): E enters k_r through k_n, and
  # a recommendation must hold for the calibration's rolling cases too
  table3_shear_rate_rolling:
    base: {particles: 1000, strain: 5.0, rolling_friction: 0.2}
    vary:
      - [{inertial_number: 1.0e-3}, {inertial_number: 3.0e-3}, {inertial_number: 1.0e-2}]
  table5_youngs_modulus_rolling:
    base: {particles: 1000, inertial_number: 3.0e-3, strain: 5.0, rolling_friction: 0.2}
    vary:
      - [{youngs_modulus_Pa: 2.5e7}, {youngs_modulus_Pa: 2.5e8}, {youngs_modulus_Pa: 2.5e9}]
  timestep:
    base: {particles: 1000, inertial_number: 3.0e-3, strain: 5.0}
    vary:
      - [{timestep_fraction: 0.1}, {timestep_fraction: 0.25}, {timestep_fraction: 0.5}]
  table4_particle_number_rolling:
    base: {inertial_number: 3.0e-3, strain: 5.0, rolling_friction: 0.2}
    vary:
      - [{particles: 250}, {particles: 500}, {particles: 1000}, {particles: 2000}, {particles: 4000}]
  timestep_rolling:
    base: {particles: 1000, inertial_number: 3.0e-3, strain: 5.0, rolling_friction: 0.2}
    vary:
      - [{timestep_fraction: 0.1}, {timestep_fraction: 0.25}, {timestep_fraction: 0.5}]
  rolling_stiffness:             # sensitivity of mu* to the rolling stiffness mapping (EPSD)
    base: {particles: 1000, inertial_number: 3.0e-3, strain: 5.0, rolling_friction: 0.1}
    vary:
      - [{rolling_stiffness_factor: 0.1}, {rolling_stiffness_factor: 1.0}, {rolling_stiffness_factor: 10.0}]
  table7_rolling_models:
    compare_with: table7_rolling_models
    base: {particles: 1000, inertial_number: 3.0e-3, strain: 4.0}
    vary:
      - [{sliding_friction: 0.15}, {sliding_friction: 0.25}, {sliding_friction: 0.35}, {sliding_friction: 0.45}]
      - [{rolling_friction: 0.0}, {rolling_friction: 0.05}, {rolling_friction: 0.10}, {rolling_friction: 0.15}]
      - [{rolling_model: cdt}, {rolling_model: epsd, rolling_damping_eta_r: 0.0},
         {rolling_model: epsd, rolling_damping_eta_r: 0.3}, {rolling_model: epsd2}]
  # which stress the paper's mu* is over (issue 28.1): the same pairs under mean-pressure control
  # (eq 26) and under normal-stress control (sigma_zz by the height alone, as the FT4's head);
  # each run's table row has tau/P and tau/sigma_zz with their SE
  stress_control:
    base: {particles: 1000, inertial_number: 3.0e-3, strain: 5.0}
    vary:
      - [{sliding_friction: 0.25, rolling_friction: 0.0}, {sliding_friction: 0.25, rolling_friction: 0.10},
         {sliding_friction: 0.25, rolling_friction: 0.20}, {sliding_friction: 0.45, rolling_friction: 0.15}]
      - [{stress_control: mean_pressure}, {stress_control: normal_stress}]
  recommended_check:            # the headline points again, on the recommended settings: their
    settings: recommended       # mu* against the N = 4000, I = 1e-3, 6-strain runs of hss.runs
    vary:
      - [{sliding_friction: 0.25, rolling_friction: 0.0}, {sliding_friction: 0.25, rolling_friction: 0.2}]
  stability:
    kind: stability
    base: {particles: 300, inertial_number: 1.0e-2, strain: 1.0, steady_strain_min: 0.3, unvalidated_numerics: true}
    vary:
      - [{timestep_rule: t_bc, timestep_fraction: 0.01}, {timestep_rule: t_bc, timestep_fraction: 0.02},
         {timestep_rule: t_bc, timestep_fraction: 0.05}, {timestep_rule: t_bc, timestep_fraction: 0.1},
         {timestep_rule: t_bc, timestep_fraction: 0.2}, {timestep_rule: t_bc, timestep_fraction: 0.5},
         {timestep_fraction: 0.05}, {timestep_fraction: 0.1}, {timestep_fraction: 0.2},
         {timestep_fraction: 0.5}, {timestep_fraction: 1.0},
         {youngs_modulus_Pa: 2.5e10}, {sliding_friction: 0.0}, {sliding_friction: 1.0},
         {rolling_friction: 0.5}, {inertial_number: 0.1},
         {engine: native, rolling_model: sds, rolling_friction: 0.2}]
  stability_timestep_E:         # the largest stable time step for each E (Rayleigh fractions)
    kind: stability
    base: {particles: 300, inertial_number: 1.0e-2, strain: 1.0, steady_strain_min: 0.3, unvalidated_numerics: true}
    vary:
      - [{youngs_modulus_Pa: 2.5e7}, {youngs_modulus_Pa: 2.5e8}, {youngs_modulus_Pa: 2.5e9},
         {youngs_modulus_Pa: 2.5e10}]
      - [{timestep_fraction: 0.25}, {timestep_fraction: 0.5}, {timestep_fraction: 0.75},
         {timestep_fraction: 1.0}]
# The FT4 shear test in HSS (issue 28): pre-shear at 5 and 9 kPa under normal-stress control,
# four shear points each; (0.25, 0) and a rolling pair near the glass beads' calibrated mu_r
shear_test:
  base: {particles: 1000, inertial_number: 3.0e-3, strain: 4.0}
  pairs: [[0.25, 0.0], [0.25, 0.25]]
  pre_shear_stresses_Pa: [5000.0, 9000.0]
  normal_stress_fractions: [0.8, 0.6, 0.4, 0.2]
  seeds: [4242, 10007, 20011]   # three packings per test: a locus' points share one (repeated samples)
  calibrated_pair: {mu_r_offsets: [-0.08, 0.08]}   # issue 28 items 5-6: wide enough that the line outruns the seeds scatter
# Calibration of glass beads (paper section 5.2): numerics from the default profile's measured
# trade (docs/measured/default_trade.csv), at the material's E (a calibrated mu_r belongs to the
# E it was calibrated at: EPSD's k_r follows k_n).
calibration:
  material: glass_beads
  experiment: {file: data/experimental/glass_beads/ft4_shear_cell.yaml}
  sliding: {file: data/experimental/glass_beads/sliding_test.csv}
  bulk_friction: tau_over_sigma_zz
  base: {particles: 2000, inertial_number: 3.0e-3, strain: 4.0, timestep_fraction: 0.25,
         rolling_model: epsd, rolling_damping_eta_r: 0.3}
  numerics_source: >
    docs/measured/default_trade.csv (rolling case): N = 2000 -0.006 +- 0.003, I = 3e-3 -0.0004 +- 0.005,
    dt = 0.25 T_R +0.002 +- 0.005, 4 strain of window -0.0006 +- 0.0025 against the most accurate settings
  numerics_predicted_mu_star_error: 0.01
  mu_range: [0.05, 0.45]
  # wider than the sweep's 0.25: with tau/sigma_zz glass beads need mu_r ~ 0.25 at the sliding
  # test's mu, and an interval cut by the range is no interval
  mu_r_range: [0.0, 0.4]
  initial_runs: 6
  batch: 2
  max_runs: 16
  target_sd_mu_r: 0.005
  report_E: [2.5e+7, 2.5e+9]    # what softer or stiffer particles would need
  verification_seeds: [4242, 10007, 20011]   # the calibrated pair run on three packings (4242: hss.defaults')
  # the stated intervals against a known truth (issue 27.2): closed loops of this design on the
  # analytic surrogate, 6 hidden pairs x 2 sliding-test cases x 2 scatter factors each (1.5: about
  # what the replicas found of the SE stated before the steady estimator)
  # and the joint posterior with a sheared solid fraction to +- 0.005 (a bulk density to ~1 %)
  coverage: {replications: 10, scatter_factors: [1.0, 1.5], solid_fraction_pm: 0.005}
sweep:                          # paper Fig. 7: the grid on the calibration's numerics
  mu: [0.05, 0.15, 0.25, 0.35, 0.45]
  mu_r: [0.0, 0.05, 0.10, 0.15, 0.20, 0.25]
replicas:                       # is a run's SE its scatter (issue 27.1)? target replicas, not in all
  # the no-rolling headline pair, the calibrated point of the default design, and the valley's
  # far end; 8 packings each on the calibration's base (its first seed is the base's own run)
  pairs: [[0.25, 0.0], [0.22, 0.26], [0.45, 0.10]]
  seeds: [4242, 10007, 20011, 30011, 40009, 50021, 60013, 70001]
networks:                       # HSS force networks (paper Figs. 8-9): the two headline runs of hss.runs,
  runs:                         # continued from their end restarts with contact dumps
    - {sliding_friction: 0.25, rolling_friction: 0.0}
    - {sliding_friction: 0.25, rolling_friction: 0.2}
  strain: 1.0                   # 100 snapshots 0.01 strain apart, ~9000 contacts each at N = 4000
  snapshots: 100
  force_bins: 30
  force_range: [1.0e-3, 10.0]
  angle_bins: 72
report:                         # the reproduction report (rule report) and docs/measured/ (rule snapshots)
  verdict_z: {agrees: 2.0, tension: 3.0}   # the one verdict rule on |z| (shearcal.report.verdict)
  # judged per paper number: tau/sigma_zz (tau/P shown beside). Measured: the paper's HSS mu* are
  # tau/sigma_zz, and tau/P is ruled out (docs/measured/default_stress_control.md)
  observable: mu_star_zz
  budget_wall_hours: 8.0        # overnight on the 2-core machine (the cost ledger says within or over)
  snapshot_files:              # docs/measured/default_<name> <- results/default/<path> (make snapshots)
    reproduction.md: report/reproduction.md
    cost.md: report/cost.md               # the jobs' wall and CPU hours per stage (benchmark files)
    table6.md: ft4/table6.md              # the FT4 stage's Table 6: every run, the torque budget, costs
    ft4_figure9.png: ft4/figure9.png
    ft4_figure10.png: ft4/figure10.png
    ft4_figure11.png: ft4/figure11.png
    ft4_figure12.png: ft4/figure12.png
    ft4_cell_size.md: ft4/cell_size/table.md   # the local method's cell size
    ft4_cell_size.png: ft4/cell_size/figure.png
    table8.md: wall_friction/table8.md    # the wall-friction stage's Table 8, mu_w's effect on mu_r
    wall_friction_figure13.png: wall_friction/figure13.png
    report_table3.md: report/table3.md
    report_table4.md: report/table4.md
    report_table5.md: report/table5.md
    report_table6.md: report/table6.md
    report_table7.md: report/table7.md
    report_table8.md: report/table8.md
    report_items.csv: report/items.csv
    figure8.png: report/figure8.png
    report_figure9.png: report/figure9.png   # the HSS and the cell halves on one axes
    networks_fabric.md: networks/fabric.md
    hss_summary.md: hss/summary.md
    engines.csv: benchmark/engines.csv
    engines.md: benchmark/engines.md
    table3_shear_rate.md: studies/table3_shear_rate/table.md
    table4_particle_number.md: studies/table4_particle_number/table.md
    table5_youngs_modulus.md: studies/table5_youngs_modulus/table.md
    table4_particle_number_rolling.md: studies/table4_particle_number_rolling/table.md
    timestep.md: studies/timestep/table.md
    timestep_rolling.md: studies/timestep_rolling/table.md
    replicas.md: replicas/replicas.md     # a run's SE against its replicas' scatter (target replicas, not in all)
    replicas.png: replicas/replicas.png
    rolling_stiffness.md: studies/rolling_stiffness/table.md
    stability.md: studies/stability/table.md
    stability_timestep_E.md: studies/stability_timestep_E/table.md
    stability_timestep_E.png: studies/stability_timestep_E/figure.png
    stress_control.md: shear_test/stress_control.md   # which stress the paper's mu* is over (issue 28.1)
    yield_locus.md: shear_test/yield_locus.md          # the shear test in HSS: loci, UYS, MPS, FFc
    yield_locus_mu0.25_mur0.png: shear_test/yield_locus_mu0.25_mur0.png
    yield_locus_mu0.25_mur0.25.png: shear_test/yield_locus_mu0.25_mur0.25.png
    recommended_check.md: studies/recommended_check/table.md
    table7_rolling_models.md: studies/table7_rolling_models/table.md
    table7.png: studies/table7_rolling_models/figure.png
    trade.csv: convergence/trade.csv
    trade.png: convergence/trade.png
    recommended.yaml: convergence/recommended.yaml
    run_length.csv: convergence/run_length.csv
    calibration.md: calibration/calibration.md
    calibration_figure7.png: calibration/figure7.png
    calibration_map.png: calibration/map.png
    calibration_verification.md: calibration/verification.md   # the calibrated pair run directly (issue 27.6)
    calibration_coverage.md: calibration/coverage.md   # the stated intervals against a known truth (issue 27.2)
    calibration_locus.md: calibration/locus/locus.md      # mu_r from the locus slope beside the steady ratio (issue 28.5-6)
    calibration_locus.png: calibration/locus/locus_calibration.png
    yield_locus_calibrated.png: calibration/locus/yield_locus_calibrated.png
    sweep.md: sweep/sweep.md
    figure7.png: sweep/figure7.png
ft4:                            # the FT4 shear cell (paper sections 2.2, 4.2; Table 6, Figs. 9-12): see README
  cells:                        # every length in particle diameters d_p (the paper: R_e 50, R_c 48, R_i 6)
    small:                      # a scaled cell: R_e = 10 d_p, 2 d_p head-cup gap as in the paper
      cup_radius_dp: 10.0
      blade_tip_radius_dp: 8.0
      blade_root_radius_dp: 1.2 # R_i / R_e as the paper's 3 / 25
      blade_height_dp: 4.0      # not given by the paper; the sensitivity is a run of its own (below)
      blade_count: 18
      head_particle_diameter_dp: 1.0
      head_particle_spacing_dp: 0.6   # overlapping head spheres: no bed particle passes a blade
      # the loose fill to the head disc (14,120 particles; consolidated ~40 d_p). Cup and base
      # must hold the bed against the shear band's torque at mu_w = 0.1: a 34 d_p fill (~21 d_p
      # under the blades) turned with the head at (0.45, 0.15) and (0.25, 0.20), mu* ~ 0.46;
      # 60 d_p sheared (0.45, 0.15): local mu* 0.475 +- 0.009 (2026-12-17)
      bed_height_dp: 60.0
  defaults:
    cell_name: small
    loading: paper              # paper: head at a fixed height, base servo; instrument: the head's stress held
    engine: plugin
    rolling_model: epsd
    rolling_damping_eta_r: 0.3
    sliding_friction: 0.25
    rolling_friction: 0.0
    wall_friction: 0.1          # cup and base during shear (0 while consolidating), the paper's mu_w
    normal_stress_Pa: 5000.0    # the paper's I ~ 3e-4 at 3 RPM fits ~5 kPa; the HSS runs' pressure
    inertial_number: 3.0e-3     # through eq. 29 (band height below): the HSS studies' base rate
    shear_band_height_dp: 10.0  # eq. 29's H (the paper: ~10 d_p)
    rotation_deg: 60.0          # head rotation simulated
    discard_deg: 20.0           # the start-up left out (the paper: 2 s of 7)
    snapshots: 10               # snapshots of the steady window for the local method and networks
    timestep_fraction: 0.25     # of the Rayleigh time (the HSS studies' recommended numerics)
    fill_spacing_dp: 1.03       # simple-cubic fill with jitter (phi ~ 0.45)
    seed: 4242
    servo_fast_strain_rate: 10.0   # base speed while the loose bed compacts [1/s x bed height]
    servo_strain_rate: 1.5      # proportional servo gain at full error [1/s x bed height]
    consolidate_chunk_steps: 5000
    consolidate_max_chunks: 60
    stress_settle_tolerance: 0.02
    settle_speed_m_s: 0.015     # consolidation ends when the rms bed speed is below this
    # a viscous drag (time constant m/gamma) while the jammed, frictionless bed settles: without
    # it the 60 d_p bed rang (base and head stress swapping 12.8 / 0.3 kPa) for 170k+ steps in
    # the instrument's scheme; with 1 ms it settled in 68,000 steps (2026-12-17). Off before the shear.
    settle_damping_time_s: 1.0e-3
    gravity_m_s2: 9.81
    leak_fraction_bound: 0.02   # bed particles above the head disc, as a fraction of the bed
    shear_zone_dp: [0.0, 5.0]   # the local method's z band: 0-5 d_p below the blades' lower edge
    # the local method's cells: 1.25 d_p, the coarsest size of the cell-size study (rule
    # ft4_cell_size) in this 10 d_p cup within 0.01 of 1 d_p at all three Table 6 pairs; the
    # paper's 3.2 d_p (0.064 R_e in its 50 d_p cup, 0.32 R_e here) read 0.038-0.053 low: its
    # ring astride the blade root R_i weighs a quarter of the radial mean (2026-12-17)
    coarse_graining_cell_dp: 1.25
    flow_near_depth_dp: [1.0, 4.0]
    flow_far_depth_dp: 10.0
    torque_balance_tolerance: 0.05
  runs:                         # Table 6's three pairs, and the checks
    - {sliding_friction: 0.45, rolling_friction: 0.15}
    - {sliding_friction: 0.25, rolling_friction: 0.20}
    - {sliding_friction: 0.25, rolling_friction: 0.0}
    - {sliding_friction: 0.25, rolling_friction: 0.0, loading: instrument}
    - {sliding_friction: 0.25, rolling_friction: 0.0, inertial_number: 1.0e-3}   # the 3 vs 1 RPM check (Omega / 3)
    - {sliding_friction: 0.25, rolling_friction: 0.0, tag: blade6, cell_overrides: {blade_height_dp: 6.0}}   # blade height
    # a cheaper model of the same measurement: the 34 d_p fill (~21 d_p under the blades, half
    # the spheres) holds the bed at mu* ~ 0.31 (it turned with the head at mu* ~ 0.46)
    - {sliding_friction: 0.25, rolling_friction: 0.0, tag: bed34, cell_overrides: {bed_height_dp: 34.0}}
  table_pairs: [[0.45, 0.15], [0.25, 0.20], [0.25, 0.0]]
  # a second fill of each pair: one run's local mu* moved 0.027 between two fills at (0.45, 0.15)
  # (SE 0.007 each; 2026-12-20), so Table 6 is a mean over two fills (+1 bed, shared, 3 runs, ~10 min)
  table_extra_seeds: [4343]
  # the local method's cell size (rule ft4_cell_size): the paper's four and finer ones, for
  # a cup of 10 d_p where the paper's 3.2 d_p is 0.32 R_e, not its 0.064 R_e
  cell_size_study_dp: [7.0, 5.1, 3.9, 3.2, 2.5, 2.0, 1.6, 1.25, 1.0]
wall_friction:                  # Table 8, Fig. 13 (paper A.2): FT4 runs over the cup's wall friction mu_w
  pair: [0.45, 0.15]            # (mu, mu_r) of the study (the paper's)
  mu_w: [0.05, 0.10, 0.15, 0.20]   # the paper's; its 0.05 rotated rigidly (no mu*)
  loadings: [paper, instrument] # the paper's base servo and the instrument's head loading: how much is the wall
  run_overrides: {}             # ft4 run keys set for every run of the study (e.g. cell_name); runs are FT4 runs
  mu_w_uncertainty: 0.05        # the +- on mu_w whose effect on the calibrated mu_r is reported
  calibration_sensitivity: true # divide by the calibration's d mu*/d mu_r (calibration/calibration.nc)
benchmark:                      # engine speed (rule benchmark_engines): quote only from a quiet machine
  strain: 0.05
  repeats: 3                    # packings per case: the scaling of 2 ranks varies by a few % between them
convergence:
  tolerance_mu_star: 0.01
  knobs:
    inertial_number: {study: table3_shear_rate, reference: min, also: {rolling: table3_shear_rate_rolling}}
    particles: {study: table4_particle_number, reference: max, also: {rolling: table4_particle_number_rolling}}
    youngs_modulus_Pa: {study: table5_youngs_modulus, reference: max, also: {rolling: table5_youngs_modulus_rolling}}
    timestep_fraction: {study: timestep, reference: min, also: {rolling: timestep_rolling}}
    rolling_stiffness_factor: {study: rolling_stiffness, reference: 1.0}
runner:
  mpi_ranks: 2
  launcher: local               # 'srun' on a SLURM cluster (config/profiles/slurm sets it)
  progress_every_s: 60
cluster:                        # job sizes on a cluster (runner.launcher: srun); reruns nothing
  # the wheel's MPICH wires up via SLURM's PMI2 (--mpi=none: N separate 1-rank runs); its UCX
  # netmod failed MPI_Init under srun in 3 of 63 tries on the test cluster ("UCX ERROR failed to
  # unpack address, invalid bandwidth 0.00", cf. pmodels/mpich#7417), libfabric (ofi) in 0 of
  # 55; --kill-on-bad-exit: a rank that dies ends the step (the other would wait for ever)
  srun_command: env MPICH_CH4_NETMOD=ofi srun --mpi=pmi2 --kill-on-bad-exit=1
  # measured: whole HSS jobs (set-up, restarts and series output included), atom-steps per
  # CPU-second of the default profile's quiet runs on 2 ranks (run.nc atom_steps_per_cpu_second,
  # CPU/wall >= 1.8): median 2.9e6 at N = 1000 (14 runs), 3.5e6 at N = 2000 (17); 2026-12-20.
  # The engine benchmark's shear loop alone (7.81e6 on 1 rank at N = 4000,
  # docs/measured/default_engines.md) made requested runtimes 2.4x short: with the x2 safety
  # factor below, a job would have hit its time limit
  atom_steps_per_second_per_task: 3.0e6
  # HSS runs of LAMMPS's own pair granular (engine: native): its shear loop is 2.60x (rolling
  # none) and 3.13x (sds) slower than the plugin's (docs/measured/default_engines.md), so
  # 3.0e6 / 3.13. At the plugin's rate a native job would ask for a third of the time it takes
  native_atom_steps_per_second_per_task: 0.95e6
  # the FT4 cell: the default shear runs on 2 ranks, quiet, 4.1e6-4.8e6 atom-steps/s (bed and
  # head spheres; run.nc atom_steps_per_second, 2026-12-17): 2.4e6 per task at efficiency 0.9
  ft4_atom_steps_per_second_per_task: 2.4e6
  # a launch that prints no banner this long is stopped and started again: the wheel's MPICH
  # spins in MPI_Init for ever when a dead step left /dev/shm/mpich_shm_* under its name (a
  # cluster that numbers jobs from 1 again; the test cluster avoids and cleans those, issue 15)
  start_timeout_s: 120
  start_attempts: 3
  parallel_efficiency: 0.9
  atoms_per_task: 1000          # N = 4000 -> 4 tasks; small boxes -> min_tasks
  min_tasks: 2
  max_tasks: 64
  runtime_safety_factor: 2.0
  runtime_min_minutes: 10
  runtime_max_minutes: 2880     # 2 days; a run killed at the limit resumes from its restarts
  # compression + settling before the shear, in compression chunks: 12 measured (11 + 1) in the
  # smoke run plugin-epsd_mu0.25_mur0.2_eta0.3_E2.5e8_N300_I0.01 (its LAMMPS log)
  setup_chunks: 12
  mem_mb_per_task: 500
  mem_mb_per_atom: 0.25         # the local rule's old estimate: 500 MB + N/4 MB
