# Paper profile: an overlay on config/config.yaml with Angus et al. (2020)'s exact HSS settings
# (cluster scale: ~1.6e8 steps per run). Overlay rules: see config/smoke.yaml.
profile: paper
hss:
  defaults:
    particles: 4000
    # gamma_dot = 0.0252 1/s: I = 6.447e-6 with d_p (eq 27 as written; 9.12e-6 with r_p, Table 3)
    inertial_number: 6.446958e-6
    strain: 11.0
    steady_strain_min: 2.0
    output_interval_strain: 0.01
    compression_strain_rate: 50.0
    timestep_rule: t_bc
    timestep_fraction: 0.02
    # the paper's dt is 0.62 Rayleigh times at E = 0.25 GPa, beyond the 0.5 our time-step study
    # validated: reproduced as published, marked numerics_validated = 0
    unvalidated_numerics: true
  runs:
    - {sliding_friction: 0.25, rolling_friction: 0.0}
    - {sliding_friction: 0.25, rolling_friction: 0.2}
    - {sliding_friction: 0.45, rolling_friction: 0.15}
runner:
  mpi_ranks: 28
  progress_every_s: 600
# The paper's own convergence studies (Tables 3-5) at its settings: cluster scale (each run is
# ~1e11-1e12 atom-steps). Inertial numbers with d_p (eq 27 as written): the paper's Table 3 I
# values use r_p and are sqrt(2) larger.
studies:
  table3_shear_rate:            # gamma_dot = 0.00252, 0.0126, 0.0252 1/s
    compare_with: table3_shear_rate
    base: {particles: 6000, youngs_modulus_Pa: 2.5e7}
    vary:
      - [{inertial_number: 6.446958e-7}, {inertial_number: 3.223479e-6}, {inertial_number: 6.446958e-6}]
  table4_particle_number:
    compare_with: table4_particle_number
    base: {youngs_modulus_Pa: 2.5e7}
    vary:
      - [{particles: 2000}, {particles: 4000}, {particles: 6000}]
  table5_youngs_modulus:
    compare_with: table5_youngs_modulus
    vary:
      - [{youngs_modulus_Pa: 2.5e7}, {youngs_modulus_Pa: 2.5e8}, {youngs_modulus_Pa: 2.5e9}]
  # the default profile's studies that the paper profile does not run
  table3_shear_rate_rolling: null
  table5_youngs_modulus_rolling: null
  timestep: null
  table4_particle_number_rolling: null
  timestep_rolling: null
  rolling_stiffness: null
  table7_rolling_models: null
  recommended_check: null
  stability: null
  stability_timestep_E: null
benchmark: null
convergence:
  tolerance_mu_star: 0.01
  knobs:
    inertial_number: {study: table3_shear_rate, reference: min}
    particles: {study: table4_particle_number, reference: max}
    youngs_modulus_Pa: {study: table5_youngs_modulus, reference: max}
    timestep_fraction: null
    rolling_stiffness_factor: null
calibration:                    # the paper's own HSS settings (hss.defaults above) for every run
  base: {rolling_model: epsd, rolling_damping_eta_r: 0.3}
  numerics_source: the paper's HSS settings (section 4.1; dt beyond the validated range, see hss.defaults)
  numerics_predicted_mu_star_error: 0.01

# The paper's FT4 cell (section 2.2, 4.2): R_e = 25 mm, R_c = 24 mm, R_i = 3 mm with d_p = 0.5 mm,
# 3 RPM for 7 s with the first 2 s left out (126 and 36 degrees), the 1 RPM check the same 7 s;
# the paper's coarse-graining cells of 3.2 d_p (0.064 R_e) and its mesh study. Cluster scale:
# `python -m shearcal sizing config/paper.yaml`.
ft4:
  cells:
    paper:
      cup_radius_dp: 50.0
      blade_tip_radius_dp: 48.0
      blade_root_radius_dp: 6.0
      blade_height_dp: 4.0      # not given by the paper: the default cell's (its sensitivity: README)
      blade_count: 18
      head_particle_diameter_dp: 1.0
      head_particle_spacing_dp: 0.6
      # the paper's ~800k particles fill ~44 mm at phi ~ 0.6: a loose fill (phi ~ 0.45) of ~59 mm
      bed_height_dp: 117.0
  defaults:
    cell_name: paper
    omega_rpm: 3.0
    rotation_deg: 126.0
    discard_deg: 36.0
    coarse_graining_cell_dp: 3.2
  runs:
    - {sliding_friction: 0.45, rolling_friction: 0.15}
    - {sliding_friction: 0.25, rolling_friction: 0.20}
    - {sliding_friction: 0.25, rolling_friction: 0.0}
    - {sliding_friction: 0.25, rolling_friction: 0.0, loading: instrument}
    - {sliding_friction: 0.25, rolling_friction: 0.0, omega_rpm: 1.0, rotation_deg: 42.0, discard_deg: 12.0}
  cell_size_study_dp: [7.0, 5.1, 3.9, 3.2]
  # one fill per pair, as the paper: a bed of ~800k spheres averages over 25x the small cell's
  # shear zone, and each extra fill would cost ~900 core-hours
  table_extra_seeds: []

report:                         # docs/measured/ holds the default profile's snapshots: none of this profile by default
  snapshot_files: null
  budget_wall_hours: null       # a cluster profile: sized per job (python -m shearcal sizing), no one machine's night
