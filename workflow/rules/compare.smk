# The comparison methods of one station, on what the configured ones see: the calibrations
# of evaluate.calibration_methods, and OpenCV SGBM with its defaults on the dense stage's
# rectified pair. The evaluations of calibrate and dense score them.
rule compare_calibrate:
    input:
        config=stage_config("compare_calibrate"),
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
        f"{LOGS}/compare_calibrate/{{station}}.log",
    benchmark:
        f"{BENCH}/compare_calibrate/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony compare --stage calibrate --config {input.config} {params.folders} --station {wildcards.station} > {log} 2>&1"


rule compare_dense:
    input:
        config=stage_config("compare_dense"),
        left=rules.render.output.left,
        right=rules.render.output.right,
        cameras=rules.render.output.cameras,
        calib=rules.calibrate.output.calib,
        dense=rules.dense.output.info,
    output:
        info=f"{RESULTS}/pairs/{{station}}/compare_dense.json",
        depth=f"{RESULTS}/pairs/{{station}}/compare_dense.npz",
    params:
        folders=folders(renders="input.left:2", pairs="output.info:2"),
    log:
        f"{LOGS}/compare_dense/{{station}}.log",
    benchmark:
        f"{BENCH}/compare_dense/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony compare --stage dense --config {input.config} {params.folders} --station "
        "{wildcards.station} > {log} 2>&1"
