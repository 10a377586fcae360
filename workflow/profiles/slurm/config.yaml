# The cluster profile: every job but the stage configs and a study's copies goes through
# sbatch (snakemake-executor-plugin-slurm), with the threads, memory and runtime of its
# rule (`threads:`, `resources:` in workflow/rules/: twice the largest resident memory and
# ten times the longest job of the default mission as measured, at least 1000 MB and
# 5 min). `make test-slurm` runs it on the single-node SLURM of scripts/slurm-single-node
# (partition and account colony). For a real cluster give yours on the command line
# (--default-resources slurm_partition=P slurm_account=A) or in a profile of your own:
# README, "A cluster (SLURM)".
executor: slurm
jobs: 64
local-cores: 1
default-resources:
  slurm_partition: colony
  slurm_account: colony
  mem_mb: 1000
  runtime: 10
show-failed-logs: true
printshellcmds: false
latency-wait: 30
force-use-threads: true
rerun-triggers: [mtime, params, input, code]
set-threads:
  # Dr.Jit uses every core it is given; the pixels do not depend on how many.
  render: 2
