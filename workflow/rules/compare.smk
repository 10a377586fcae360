# The comparison calibrations (evaluate.calibration_methods) of one station, on the images
# and priors the configured method sees; the evaluation of calibrate scores them.
rule compare:
    input:
        config=stage_config("compare"),
        left=rules.render.output.left,
        right=rules.render.output.right,
        cameras=rules.render.output.cameras,
        calib=rules.calibrate.output.calib,
        matches=rules.calibrate.output.matches,
    output:
        info=f"{RESULTS}/pairs/{{station}}/compare.json",
        matches=f"{RESULTS}/pairs/{{station}}/compare.npz",
    params:
        folders=folders(renders="input.left:2", pairs="output.info:2"),
    log:
        f"{LOGS}/compare/{{station}}.log",
    benchmark:
        f"{BENCH}/compare/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    shell:
        "colony compare --config {input.config} {params.folders} --station {wildcards.station} > {log} 2>&1"
