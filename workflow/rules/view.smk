# Views of the map from where no robot stood (pipeline.view): the viewpoints, chosen from the
# plan; the simulator's GT renders there (run early, beside the stations'); the map's.
rule viewpoints:
    input:
        config=stage_config("view"),
        world=rules.world.output.world,
        stations=rules.plan.output.stations,
    output:
        viewpoints=f"{RESULTS}/viewpoints/viewpoints.json",
    params:
        folders=folders(world="input.world:1", plan="input.stations:1", viewpoints="output.viewpoints:1"),
    log:
        f"{LOGS}/viewpoints.log",
    benchmark:
        f"{BENCH}/viewpoints.tsv"
    threads: 1
    # with the renders' priority, or the GT renders behind it wait for both cores until
    # the pair stages are done, and take 20 s at the mission's tail
    priority: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony view --choose --config {input.config} {params.folders} > {log} 2>&1"


rule render_views:
    input:
        config=stage_config("render"),
        world=rules.world.output.world,
        parts=rules.world.output.parts,
        textures=rules.world.output.textures,
        viewpoints=rules.viewpoints.output.viewpoints,
    output:
        # ground truth: only evaluation reads it
        views=directory(f"{RENDERS}/views"),
    params:
        folders=folders(world="input.world:1", renders="output.views:1"),
        viewpoints=lambda wildcards, input: os.path.dirname(input.viewpoints),
    log:
        f"{LOGS}/render_views.log",
    benchmark:
        f"{BENCH}/render_views.tsv"
    threads: 2
    priority: 1
    resources:
        mem_mb=1500,
        runtime=10,
    shell:
        "colony render --config {input.config} {params.folders} --viewpoints {params.viewpoints} "
        "--threads {threads} > {log} 2>&1"


rule view:
    input:
        config=stage_config("view"),
        viewpoints=rules.viewpoints.output.viewpoints,
        poses=rules.integrate.output.poses,
        info=rules.integrate.output.info,
        clouds=station_files(f"{RESULTS}/pairs/{{station}}/dense.ply"),
        depth=station_files(f"{RESULTS}/pairs/{{station}}/depth.npy"),
        left=station_files(f"{RENDERS}/{{station}}/left.png"),
        cameras=station_files(f"{RENDERS}/{{station}}/cameras.json"),
    output:
        views=directory(f"{RESULTS}/views"),
    params:
        folders=folders(renders="input.cameras:2", pairs="input.clouds:2", map="input.info:1", viewpoints="input.viewpoints:1", views="output.views:0"),
    log:
        f"{LOGS}/view.log",
    benchmark:
        f"{BENCH}/view.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    shell:
        "colony view --config {input.config} {params.folders} > {log} 2>&1"
