# Smoke profile: tiny systems, the whole DAG in a few minutes (CI). Numbers are not physics-grade.
profile: smoke
material:
  youngs_modulus_Pa: 2.5e8
  poisson_ratio: 0.3
  restitution: 0.9
  density_kg_m3: 2500.0
  diameter_m: 5.0e-4
contact:
  tangential_damping: paper
hss:
  defaults:
    engine: plugin              # shearcal granular/paper: the paper's Hertz-Mindlin + EPSD
    rolling_model: epsd
    rolling_damping_eta_r: 0.3
    sliding_friction: 0.25
    rolling_friction: 0.0
    particles: 300
    pressure_Pa: 5000.0
    inertial_number: 1.0e-2
    strain: 1.5
    steady_strain_min: 0.5
    output_interval_strain: 0.01
    initial_solid_fraction: 0.2
    compression_strain_rate: 2.0
    pressure_gain: 0.3
    timestep_rule: rayleigh
    timestep_fraction: 0.25
    seed: 4242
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
    base: {particles: 200, strain: 1.0, steady_strain_min: 0.3}
    vary:
      - [{timestep_rule: rayleigh, timestep_fraction: 0.05}, {timestep_rule: rayleigh, timestep_fraction: 0.5},
         {timestep_rule: t_bc, timestep_fraction: 0.02}, {timestep_rule: t_bc, timestep_fraction: 0.5},
         {sliding_friction: 1.0}, {rolling_friction: 0.5}, {inertial_number: 0.1}]
benchmark:
  strain: 0.2
convergence:
  tolerance_mu_star: 0.01
  knobs:
    inertial_number: {study: table3_shear_rate, reference: min}
    particles: {study: table4_particle_number, reference: max}
    youngs_modulus_Pa: {study: table5_youngs_modulus, reference: max, also: {rolling: table5_youngs_modulus_rolling}}
    rolling_stiffness_factor: {study: rolling_stiffness, reference: 1.0}
runner:
  mpi_ranks: 1
  progress_every_s: 10
