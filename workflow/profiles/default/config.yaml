# The workflow's default profile: `snakemake --workflow-profile workflow/profiles/default`
# (the Makefile, colony study and the tests pass it; Snakemake looks for it by itself only
# beside a workflow/Snakefile, and this Snakefile is at the top). Threads per job are the rules' own
# `threads:`; Snakemake sets OMP_NUM_THREADS, OPENBLAS_NUM_THREADS, MKL_NUM_THREADS and the
# other numeric libraries' thread variables of each job to them, so parallel jobs do not
# oversubscribe the cores (two calibrations at once took 16 s, one thread each 9 s).
cores: 2
show-failed-logs: true
printshellcmds: false
# A `run:` job (the stage configs) in a thread of this process, not a new Snakemake that
# parses the workflow again (4 s per job).
force-use-threads: true
rerun-triggers: [mtime, params, input, code]
set-threads:
  # Dr.Jit uses every core it is given; the pixels do not depend on how many.
  render: 2
