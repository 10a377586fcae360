# colony workflow: world -> plan (checkpoint) -> render, calibrate, sparse
# and dense per station -> integrate -> floorplan -> evaluate -> report.
# Every rule calls the `colony` CLI, so each step runs by hand exactly as here.
from snakemake.utils import min_version, validate

min_version("9.0")

if not workflow.overwrite_configfiles:
    configfile: "configs/default.yaml"

# The stages read their section of this same file (`colony <stage> --config FILE`).
CONFIG = str(workflow.overwrite_configfiles[-1]) if workflow.overwrite_configfiles else "configs/default.yaml"
validate(config, schema="configs/schema.yaml")

# Snakemake runs up to --cores jobs at once, each with its `threads:`. Numeric libraries
# (torch, OpenBLAS, OpenMP) default to every core in each job, and parallel jobs then
# thrash: two calibrations at once took 16 s, with one thread each 9 s.
import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

RUN = config["run"]
RESULTS = f"results/{RUN}"
RENDERS = f"renders/{RUN}"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"


include: "workflow/rules/world.smk"
include: "workflow/rules/render.smk"
include: "workflow/rules/pairs.smk"
include: "workflow/rules/map.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        f"reports/{RUN}/index.html",
