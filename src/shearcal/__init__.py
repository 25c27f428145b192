"""shearcal: calibrate DEM sliding/rolling friction against shear-cell experiments.

Built on LAMMPS (GRANULAR) and Snakemake. See README.md.
"""

__version__ = "0.1.0"
