from pathlib import Path

# Shared helpers of the rule files (paths, the engine target, MPI ranks).

ENGINE = "results/engine/liggghts"
RANKS = CFG["engine"]["mpi_ranks"]
RESULTS = f"results/{SCALE}"
