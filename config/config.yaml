# Default profile: meaningful results on one 2-core machine (see README for measured costs).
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
    timestep_rule: rayleigh
    timestep_fraction: 0.25
    seed: 4242
  runs:
    - {sliding_friction: 0.25, rolling_friction: 0.0}
    - {sliding_friction: 0.25, rolling_friction: 0.2}
    # the same two points with LAMMPS's own pair_style granular (EPSD frozen into rolling sds)
    - {engine: native, rolling_model: none, sliding_friction: 0.25, rolling_friction: 0.0}
    - {engine: native, rolling_model: sds, sliding_friction: 0.25, rolling_friction: 0.2}
runner:
  mpi_ranks: 2
  progress_every_s: 60
