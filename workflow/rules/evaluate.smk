# Scoring against ground truth: each job declares the estimates and the GT files it reads.
rule evaluate_world:
    input:
        config=stage_config("evaluate_world"),
        world=rules.world.output.world,
        mesh=rules.world.output.mesh,
        occupancy=rules.world.output.occupancy,
        floorplan=rules.world.output.floorplan,
        textures=rules.world.output.textures,
    output:
        metrics=f"{RESULTS}/metrics/world.json",
    params:
        folders=folders(world="input.world:1", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_world.log",
    benchmark:
        f"{BENCH}/evaluate_world.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage world > {log} 2>&1"


rule evaluate_plan:
    input:
        config=stage_config("evaluate_plan"),
        plan=rules.plan.output.plan,
        stations=rules.plan.output.stations,
        stations_gt=rules.plan.output.stations_gt,
        occupancy=rules.world.output.occupancy,  # the driven routes are checked against it
    output:
        metrics=f"{RESULTS}/metrics/plan.json",
    params:
        folders=folders(world="input.occupancy:1", plan="input.plan:1", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_plan.log",
    benchmark:
        f"{BENCH}/evaluate_plan.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage plan > {log} 2>&1"


rule evaluate_render:
    input:
        config=stage_config("evaluate_render"),
        stations=rules.plan.output.stations,
        stations_gt=rules.plan.output.stations_gt,
        mesh=rules.world.output.mesh,
        left=station_files(rules.render.output.left),
        right=station_files(rules.render.output.right),
        depth=station_files(rules.render.output.left_depth_gt),
        right_depth=station_files(rules.render.output.right_depth_gt),
        cameras=station_files(rules.render.output.cameras),
        cameras_gt=station_files(rules.render.output.cameras_gt),
    output:
        metrics=f"{RESULTS}/metrics/render.json",
    params:
        folders=folders(world="input.mesh:1", plan="input.stations:1", renders="input.cameras:2", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_render.log",
    benchmark:
        f"{BENCH}/evaluate_render.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage render > {log} 2>&1"


rule evaluate_calibrate:
    input:
        config=stage_config("evaluate_calibrate"),
        stations=rules.plan.output.stations,
        calib=station_files(rules.calibrate.output.calib),
        matches=station_files(rules.calibrate.output.matches),
        compared=station_files(rules.compare_calibrate.output.info),
        compared_matches=station_files(rules.compare_calibrate.output.matches),
        depth=station_files(rules.render.output.left_depth_gt),
        cameras=station_files(rules.render.output.cameras),
        cameras_gt=station_files(rules.render.output.cameras_gt),
    output:
        metrics=f"{RESULTS}/metrics/calibrate.json",
    params:
        folders=folders(plan="input.stations:1", renders="input.cameras:2", pairs="input.calib:2", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_calibrate.log",
    benchmark:
        f"{BENCH}/evaluate_calibrate.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage calibrate > {log} 2>&1"


rule evaluate_sparse:
    input:
        config=stage_config("evaluate_sparse"),
        stations=rules.plan.output.stations,
        stations_gt=rules.plan.output.stations_gt,
        info=station_files(rules.sparse.output.info),
        points=station_files(rules.sparse.output.points),
        depth=station_files(rules.render.output.left_depth_gt),
        cameras=station_files(rules.render.output.cameras),
        cameras_gt=station_files(rules.render.output.cameras_gt),
    output:
        metrics=f"{RESULTS}/metrics/sparse.json",
    params:
        folders=folders(plan="input.stations:1", renders="input.cameras:2", pairs="input.info:2", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_sparse.log",
    benchmark:
        f"{BENCH}/evaluate_sparse.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage sparse > {log} 2>&1"


rule evaluate_dense:
    input:
        config=stage_config("evaluate_dense"),
        stations=rules.plan.output.stations,
        stations_gt=rules.plan.output.stations_gt,
        world=rules.world.output.world,
        calib=station_files(rules.calibrate.output.calib),
        info=station_files(rules.dense.output.info),
        compared=station_files(rules.compare_dense.output.info),
        compared_depth=station_files(rules.compare_dense.output.depth),
        depth=station_files(rules.dense.output.depth),
        mask=station_files(rules.dense.output.mask),
        left_gt=station_files(rules.render.output.left_depth_gt),
        right_gt=station_files(rules.render.output.right_depth_gt),
        cameras=station_files(rules.render.output.cameras),
        cameras_gt=station_files(rules.render.output.cameras_gt),
    output:
        metrics=f"{RESULTS}/metrics/dense.json",
    params:
        folders=folders(world="input.world:1", plan="input.stations:1", renders="input.cameras:2", pairs="input.info:2", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_dense.log",
    benchmark:
        f"{BENCH}/evaluate_dense.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage dense > {log} 2>&1"


rule evaluate_integrate:
    input:
        config=stage_config("evaluate_integrate"),
        stations=rules.plan.output.stations,
        stations_gt=rules.plan.output.stations_gt,
        poses=rules.integrate.output.poses,
        cloud=rules.integrate.output.cloud,
        info=rules.integrate.output.info,
        mesh=rules.world.output.mesh,
        cameras=station_files(rules.render.output.cameras),
        cameras_gt=station_files(rules.render.output.cameras_gt),
        # the GT surface the views saw, which the map's completeness is over
        left_gt=station_files(rules.render.output.left_depth_gt),
        right_gt=station_files(rules.render.output.right_depth_gt),
    output:
        metrics=f"{RESULTS}/metrics/integrate.json",
    params:
        folders=folders(world="input.mesh:1", plan="input.stations:1", renders="input.cameras:2", map="input.info:1", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_integrate.log",
    benchmark:
        f"{BENCH}/evaluate_integrate.tsv"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage integrate > {log} 2>&1"


rule evaluate_floorplan:
    input:
        config=stage_config("evaluate_floorplan"),
        plan=rules.floorplan.output.plan,
        svg=rules.floorplan.output.svg,
        gt=rules.world.output.floorplan,
        world=rules.world.output.world,
        traversable=rules.floorplan.output.traversable,
        occupancy=rules.world.output.occupancy,
        tours=rules.plan.output.plan,
        poses=rules.integrate.output.poses,
    output:
        metrics=f"{RESULTS}/metrics/floorplan.json",
    params:
        folders=folders(world="input.gt:1", floorplan="input.plan:1", plan="input.tours:1", map="input.poses:1", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_floorplan.log",
    benchmark:
        f"{BENCH}/evaluate_floorplan.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage floorplan > {log} 2>&1"


rule evaluate_measure:
    input:
        config=stage_config("evaluate_measure"),
        objects=rules.measure.output.objects,
        world=rules.world.output.world,
        stations=rules.plan.output.stations,
        calib=station_files(rules.calibrate.output.calib),
        info=station_files(rules.dense.output.info),
        depth=station_files(rules.dense.output.depth),
        mask=station_files(rules.dense.output.mask),
        left_gt=station_files(rules.render.output.left_depth_gt),
        cameras=station_files(rules.render.output.cameras),
        # the map's scale of each pair
        map_info=rules.integrate.output.info,
    output:
        metrics=f"{RESULTS}/metrics/measure.json",
    params:
        folders=folders(world="input.world:1", plan="input.stations:1", renders="input.cameras:2", pairs="input.info:2", map="input.map_info:1", measure="input.objects:1", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_measure.log",
    benchmark:
        f"{BENCH}/evaluate_measure.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage measure > {log} 2>&1"


rule evaluate_view:
    input:
        config=stage_config("evaluate_view"),
        world=rules.world.output.world,
        viewpoints=rules.viewpoints.output.viewpoints,
        views=rules.view.output.views,
        gt=rules.render_views.output.views,
    output:
        metrics=f"{RESULTS}/metrics/view.json",
    params:
        folders=folders(world="input.world:1", renders="input.gt:1", viewpoints="input.viewpoints:1", views="input.views:0", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_view.log",
    benchmark:
        f"{BENCH}/evaluate_view.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage view > {log} 2>&1"


# Round by round (one round for a mission that does not explore): how much of the
# building's walls the map holds, the floor plan's wall F1, distance and time.
rule evaluate_explore:
    input:
        config=stage_config("evaluate_explore"),
        plan=rules.plan.output.plan,
        world=rules.world.output.world,
        gt=rules.world.output.floorplan,
        info=rules.integrate.output.info,
        cloud=rules.integrate.output.cloud,
        floorplan=rules.floorplan.output.plan,
        rounds=explore_round_maps,
    output:
        metrics=f"{RESULTS}/metrics/explore.json",
    params:
        folders=folders(world="input.world:1", plan="input.plan:1", map="input.info:1", floorplan="input.floorplan:1", rounds="input.rounds:3", metrics="output.metrics:1"),
    log:
        f"{LOGS}/evaluate_explore.log",
    benchmark:
        f"{BENCH}/evaluate_explore.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage explore > {log} 2>&1"


# The scorecard against the run's targets, the casualties and the jobs' runtimes.
rule evaluate_summary:
    input:
        config=stage_config("evaluate_summary"),
        metrics=expand(f"{RESULTS}/metrics/{{stage}}.json", stage=STAGES, allow_missing=True),
        benchmarks=benchmark_files,
    output:
        metrics=f"{RESULTS}/metrics/summary.json",
    params:
        folders=folders(metrics="output.metrics:1", benchmarks="input.benchmarks:1"),
    log:
        f"{LOGS}/evaluate_summary.log",
    benchmark:
        f"{BENCH}/evaluate_summary.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony evaluate --config {input.config} {params.folders} --stage summary > {log} 2>&1"
