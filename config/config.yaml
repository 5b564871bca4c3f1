# Burrowing-DEM study: the one configuration file.
# Every key is documented (type, range, default, description) in config/schema/*.yaml;
# override on the command line with `snakemake --config key=value`, e.g. scale=paper.

scale: quick

engine:
  binary: results/engine/liggghts
  mpi_ranks: 1

# PFC linear contact with rolling resistance (paper Table 1)
contact:
  effective_modulus_Pa: 2.0e+8
  stiffness_ratio: 0.2
  stiffness_ratio_reading: ks_over_kn
  friction_deg: 27
  wall_friction_deg: 27
  rolling_friction: 0.7
  density_kg_m3: 2650
  timestep_fraction: 0.2

# Per-scale overrides, deep-merged over everything above.
scales:
  quick: {}
  medium: {}
  paper: {}
