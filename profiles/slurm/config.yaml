# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm, pinned in
# pyproject.toml).  Use:  snakemake --profile profiles/slurm --config scale=paper set="engine.mpi_ranks=16"
# Each simulation rule declares `threads: engine.mpi_ranks` and starts `mpirun -np <mpi_ranks>`
# inside its allocation; with no cpus_per_task set, the plugin asks SLURM for `threads` CPUs,
# so one job = one SLURM allocation of engine.mpi_ranks CPUs whatever the ranks are.
executor: slurm
jobs: 50                      # jobs queued at once
latency-wait: 60              # shared file systems are slow to show new files
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  slurm_partition: "compute"  # edit: your partition
  slurm_account: ""           # edit: your account, if the cluster needs one
  runtime: 1440               # minutes
  mem_mb_per_cpu: 2000
set-resources:
  # long simulation stages: more time (their CPUs follow their threads = engine.mpi_ranks)
  prepare_sample: {runtime: 4320}
  penetration: {runtime: 4320}
  engine: {cpus_per_task: 8, runtime: 120}
