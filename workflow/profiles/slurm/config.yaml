# SLURM cluster (SPEC 10.5): pip install snakemake-executor-plugin-slurm, then
#   snakemake --profile workflow/profiles/slurm all
# Every rule declares resources (runtime in minutes, mem_mb), which the executor turns into sbatch
# requests. IPOPT/MUMPS is not thread-safe: one solver per job, parallelism across jobs.
executor: slurm
jobs: 64
rerun-incomplete: true
latency-wait: 60
default-resources:
  slurm_account: "your_account"    # set to your allocation
  slurm_partition: "standard"      # set to your partition
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
