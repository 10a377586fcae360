# colony workflow: world -> plan (checkpoint) -> render, calibrate, sparse and dense per
# station -> integrate -> floorplan -> measure, view, export (COLMAP, TUM, GeoJSON), evaluate ->
# report.
# Every rule calls the `colony` CLI with its own config file (results/<run>/config/<stage>.yaml,
# only the sections it reads), so each step runs by hand exactly as here. Profile:
# workflow/profiles/default.
# --configfile a mission (configs/*.yaml) or a study (configs/studies/*.yaml: every variant
# a value of the {run} wildcard, jobs that agree shared, then the study's page).
from snakemake.utils import min_version

min_version("9.0")


if not workflow.overwrite_configfiles:

    configfile: "configs/default.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/config.smk"
include: "workflow/rules/world.smk"
include: "workflow/rules/plan.smk"
include: "workflow/rules/explore.smk"
include: "workflow/rules/render.smk"
include: "workflow/rules/calibrate.smk"
include: "workflow/rules/sparse.smk"
include: "workflow/rules/dense.smk"
include: "workflow/rules/compare.smk"
include: "workflow/rules/integrate.smk"
include: "workflow/rules/floorplan.smk"
include: "workflow/rules/measure.smk"
include: "workflow/rules/view.smk"
include: "workflow/rules/export.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/share.smk"
include: "workflow/rules/study.smk"


rule all:
    default_target: True
    input:
        expand("reports/{run}/index.html", run=MISSIONS),
        # a mission's exports (a study's variants export by hand: colony export)
        expand("results/{run}/export", run=MISSIONS) if STUDY is None else [],
        [] if STUDY is None else f"reports/{STUDY.name}/index.html",
