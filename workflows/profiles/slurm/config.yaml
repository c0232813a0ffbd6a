# Cluster runs through snakemake-executor-plugin-slurm (pinned in pyproject.toml):
#   snakemake --profile workflows/profiles/slurm all
# Rules declare threads, mem_mb and runtime, and MPI runs `mpi`, `tasks` (ranks),
# `cpus_per_task` and `nodes`; nothing assumes one machine or a shared /tmp. The account comes
# from sacctmgr; where that guess fails, add `slurm_account: NAME` under default-resources.
# Tested against a one-node cluster (scripts/local-slurm.sh, tests/test_slurm.py).
executor: slurm
jobs: 100
rerun-incomplete: true
keep-going: true
# job outputs written on a compute node may reach the submit host's view of a shared disk late
latency-wait: 60
default-resources:
  mem_mb: 2000
  runtime: 30
