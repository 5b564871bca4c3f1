# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm, pinned in
# pyproject.toml).  Use:  snakemake --profile profiles/slurm --config scale=paper engine.mpi_ranks=16
# Each simulation rule declares `threads: engine.mpi_ranks` and starts `mpirun -np <threads>`
# inside its allocation, so one job = one SLURM allocation of that many CPUs.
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
  cpus_per_task: 1
set-resources:
  # the simulation stages get one CPU per MPI rank (threads = engine.mpi_ranks)
  prepare_sample: {cpus_per_task: 16, runtime: 4320}
  penetration: {cpus_per_task: 16, runtime: 4320}
  burial: {cpus_per_task: 16, runtime: 1440}
  opening: {cpus_per_task: 16, runtime: 1440}
  uplift: {cpus_per_task: 16, runtime: 1440}
  engine: {cpus_per_task: 8, runtime: 120}
