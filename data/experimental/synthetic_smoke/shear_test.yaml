# NOT a measurement: a made-up shear-cell result for the smoke profile's second material,
# chosen inside the smoke sweep's reach so that the calibration loop has a valley to find.
bulk_friction_mu_star: 0.40
bulk_friction_mu_star_pm: 0.02
normal_stress_Pa: 5000.0
