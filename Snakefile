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
