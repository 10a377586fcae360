rule evaluate_world:
    input:
        config=CONFIG,
        world=rules.world.output.world,
        mesh=rules.world.output.mesh,
    output:
        f"{RESULTS}/metrics/world.json",
    log:
        f"{LOGS}/evaluate_world.log",
    benchmark:
        f"{BENCH}/evaluate_world.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "colony evaluate --config {input.config} --stage world > {log} 2>&1"


rule evaluate_plan:
    input:
        config=CONFIG,
        plan=rules.plan.output.plan,
        stations=rules.plan.output.stations,
    output:
        f"{RESULTS}/metrics/plan.json",
    log:
        f"{LOGS}/evaluate_plan.log",
    benchmark:
        f"{BENCH}/evaluate_plan.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "colony evaluate --config {input.config} --stage plan > {log} 2>&1"


rule evaluate_render:
    input:
        config=CONFIG,
        mesh=rules.world.output.mesh,
        cameras=rendered_cameras,
    output:
        f"{RESULTS}/metrics/render.json",
    log:
        f"{LOGS}/evaluate_render.log",
    benchmark:
        f"{BENCH}/evaluate_render.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=20,
    shell:
        "colony evaluate --config {input.config} --stage render > {log} 2>&1"


rule evaluate_calibrate:
    input:
        config=CONFIG,
        calib=station_files(f"{RESULTS}/pairs/{{station}}/calib.json"),
        matches=station_files(f"{RESULTS}/pairs/{{station}}/matches.npz"),
        cameras=rendered_cameras,
    output:
        f"{RESULTS}/metrics/calibrate.json",
    log:
        f"{LOGS}/evaluate_calibrate.log",
    benchmark:
        f"{BENCH}/evaluate_calibrate.tsv"
    threads: workflow.cores  # the comparison methods run per station, in parallel
    resources:
        mem_mb=3000,
        runtime=30,
    shell:
        "colony evaluate --config {input.config} --stage calibrate --jobs {threads} > {log} 2>&1"


rule evaluate_sparse:
    input:
        config=CONFIG,
        info=station_files(f"{RESULTS}/pairs/{{station}}/sparse.json"),
        points=station_files(f"{RESULTS}/pairs/{{station}}/sparse.npz"),
        cameras=rendered_cameras,
    output:
        f"{RESULTS}/metrics/sparse.json",
    log:
        f"{LOGS}/evaluate_sparse.log",
    benchmark:
        f"{BENCH}/evaluate_sparse.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "colony evaluate --config {input.config} --stage sparse > {log} 2>&1"


rule evaluate_dense:
    input:
        config=CONFIG,
        info=station_files(f"{RESULTS}/pairs/{{station}}/dense.json"),
        depth=station_files(f"{RESULTS}/pairs/{{station}}/depth.npy"),
        cameras=rendered_cameras,
    output:
        f"{RESULTS}/metrics/dense.json",
    log:
        f"{LOGS}/evaluate_dense.log",
    benchmark:
        f"{BENCH}/evaluate_dense.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    shell:
        "colony evaluate --config {input.config} --stage dense > {log} 2>&1"


rule evaluate_integrate:
    input:
        config=CONFIG,
        poses=rules.integrate.output.poses,
        cloud=rules.integrate.output.cloud,
        info=rules.integrate.output.info,
        mesh=rules.world.output.mesh,
        cameras=rendered_cameras,
    output:
        f"{RESULTS}/metrics/integrate.json",
    log:
        f"{LOGS}/evaluate_integrate.log",
    benchmark:
        f"{BENCH}/evaluate_integrate.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=20,
    shell:
        "colony evaluate --config {input.config} --stage integrate > {log} 2>&1"


rule evaluate_floorplan:
    input:
        config=CONFIG,
        plan=rules.floorplan.output.plan,
        gt=rules.world.output.world,
    output:
        f"{RESULTS}/metrics/floorplan.json",
    log:
        f"{LOGS}/evaluate_floorplan.log",
    benchmark:
        f"{BENCH}/evaluate_floorplan.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "colony evaluate --config {input.config} --stage floorplan > {log} 2>&1"


rule report:
    input:
        config=CONFIG,
        world=rules.evaluate_world.output,
        plan=rules.evaluate_plan.output,
        render=rules.evaluate_render.output,
        calibrate=rules.evaluate_calibrate.output,
        sparse=rules.evaluate_sparse.output,
        dense=rules.evaluate_dense.output,
        integrate=rules.evaluate_integrate.output,
        floorplan=rules.evaluate_floorplan.output,
    output:
        f"reports/{RUN}/index.html",
    log:
        f"{LOGS}/report.log",
    benchmark:
        f"{BENCH}/report.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "colony report --config {input.config} > {log} 2>&1"
