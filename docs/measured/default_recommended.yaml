settings:
  inertial_number: 0.003
  particles: 4000
  strain: 5.9
  timestep_fraction: 0.1
  youngs_modulus_Pa: 2500000000.0
predicted_mu_star_error: 0.007455137311490097
atom_steps: 14719984000.0
predicted_mu_star_error_by_case:
  base: 0.007455137311490097
  rolling: 0.005708596448134312
adaptive_run_length:
- sem_target: 0.005
  kind: target
  stop_strain: 3.0037493820993237
  sem_at_stop: 0.0018982945571030755
  fixed_strain: 11.0
  cost_fraction_of_fixed: 0.27306812564539307
  note: SE(mu*) = 0.0019 <= 0.005 over 1.95 strain
- sem_target: 0.0025
  kind: target
  stop_strain: 3.0037493820993237
  sem_at_stop: 0.0018982945571030755
  fixed_strain: 11.0
  cost_fraction_of_fixed: 0.27306812564539307
  note: SE(mu*) = 0.0019 <= 0.0025 over 1.95 strain
- sem_target: 0.00125
  kind: target
  stop_strain: .nan
  sem_at_stop: 0.001530778647258013
  fixed_strain: 11.0
  cost_fraction_of_fixed: .nan
  note: not reached within this run's 6.00 strain
- sem_target: 0.0010710007732932752
  kind: equal to a fixed run
  stop_strain: .nan
  sem_at_stop: 0.001530778647258013
  fixed_strain: 11.0
  cost_fraction_of_fixed: .nan
  note: not reached within this run's 6.00 strain
tolerance_mu_star: 0.01
paper_atom_steps: 649968000000.0
cheaper_than_paper_factor: 44.15548277769867
method: 'The speed/accuracy trade: error of mu* per knob against cost, and the cheapest
  safe settings.'
