# A user's own material, as a config overlay plus its measured data (data/experimental/<name>/):
#   snakemake --cores 2 calibrate --configfile config/materials/synthetic_smoke.yaml
# This one is made up (a CI check that a second material goes through the same DAG): denser,
# larger and softer than the glass beads, with its own shear test and sliding test.
profile: synthetic_smoke
material:
  youngs_modulus_Pa: 1.0e+8
  poisson_ratio: 0.25
  restitution: 0.7
  density_kg_m3: 3000.0
  diameter_m: 1.0e-3
calibration:
  material: synthetic_smoke
  # the FT4 data as the instrument gives it: mu*_exp is the pre-shear's steady tau/sigma
  experiment: {yield_locus_file: data/experimental/synthetic_smoke/yield_locus.csv}
  sliding: {file: data/experimental/synthetic_smoke/sliding_test.csv}
  # a second measurement for the joint posterior (issue 27.3): made up like the rest of this
  # material, near what its 300-sphere smoke runs read
  sheared_solid_fraction: {value: 0.59, pm: 0.005, source: "made up (the synthetic material): a CI check of the joint posterior's path"}

report:                         # docs/measured/ holds the default profile's snapshots: none of this profile by default
  snapshot_files: null
