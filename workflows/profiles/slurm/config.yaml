# Cluster runs (needs `pip install snakemake-executor-plugin-slurm`):
#   snakemake --profile workflows/profiles/slurm all
# Rules declare threads, mem_mb and runtime; nothing assumes one machine or a shared /tmp.
executor: slurm
jobs: 100
rerun-incomplete: true
keep-going: true
default-resources:
  mem_mb: 2000
  runtime: 30
