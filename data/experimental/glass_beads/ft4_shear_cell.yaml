# FT4 shear cell measurement of the glass beads (Angus et al. 2020, sections 2.2 and 5).
# mu*_exp = tau / sigma at critical state, eqs 1-2 (tau = 3/2 M_z/(pi R_c^3), sigma = F_z/(pi R_c^2)).
bulk_friction_mu_star: 0.46
bulk_friction_mu_star_pm: 0.02
sliding_friction_mu_used: 0.23     # carried forward from the sliding test (Table 1, lighter weight)
geometry:
  head_radius_Rc_m: 0.024
  cup_radius_Re_m: 0.025
  no_shear_radius_Ri_m: 0.003
  blades: 18
  rotation_rpm: 0.05
material:                          # Table 2
  diameter_m: 5.0e-4
  density_kg_m3: 2500.0
  poisson_ratio: 0.3
  restitution: 0.9
