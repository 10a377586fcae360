# The workflow's default profile (Makefile, colony sweep and the tests pass it with
# --workflow-profile workflow/profiles/default). Threads per job are the rules' own
# `threads:`; Snakemake sets OMP_NUM_THREADS, OPENBLAS_NUM_THREADS, MKL_NUM_THREADS and the
# other numeric libraries' thread variables of each job to them, so parallel jobs do not
# oversubscribe the cores (two calibrations at once took 16 s, one thread each 9 s).
cores: 2
show-failed-logs: true
printshellcmds: false
rerun-triggers: [mtime, params, input, code]
set-threads:
  # Dr.Jit uses every core it is given; the pixels do not depend on how many.
  render: 2
