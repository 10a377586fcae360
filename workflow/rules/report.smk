rule report:
    input:
        config=stage_config("report"),
        effective=stage_config("effective"),
        metrics=expand(f"{RESULTS}/metrics/{{stage}}.json", stage=[*STAGES, "summary"], allow_missing=True),
        # the figures and files the report shows
        mesh=rules.world.output.mesh,
        world_preview=rules.world.output.preview,
        map=rules.integrate.output.cloud,
        floorplan=rules.floorplan.output.svg,
        floorplan_json=rules.floorplan.output.plan,
        traversable=rules.floorplan.output.traversable,
        occupancy=rules.world.output.occupancy,
        left=station_files(rules.render.output.left),
        right=station_files(rules.render.output.right),
        left_gt=station_files(rules.render.output.left_depth_gt),
        right_gt=station_files(rules.render.output.right_depth_gt),
        features=station_files(rules.calibrate.output.features),
        gating=station_files(rules.calibrate.output.gating),
        sparse_figure=station_files(rules.sparse.output.figure),
        depth=station_files(rules.dense.output.depth),
        dense_preview=station_files(rules.dense.output.preview),
        clouds=station_files(rules.dense.output.cloud),
        views=rules.view.output.views,
        views_gt=rules.render_views.output.views,
    output:
        html="reports/{run}/index.html",
    params:
        folders=folders(world="input.mesh:1", renders="input.left:2", pairs="input.features:2", map="input.map:1", floorplan="input.floorplan:1", metrics="input.metrics:1", report="output.html:1"),
    log:
        f"{LOGS}/report.log",
    benchmark:
        f"{BENCH}/report.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony report --config {input.config} {params.folders} --effective {input.effective} > {log} 2>&1"
