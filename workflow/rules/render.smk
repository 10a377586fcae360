rule render:
    input:
        config=stage_config("render"),
        world=rules.world.output.world,
        parts=rules.world.output.parts,
        textures=rules.world.output.textures,
        stations=station_plan(rules.plan.output.stations),
        stations_gt=station_plan(rules.plan.output.stations_gt),
    output:
        left=f"{RENDERS}/{{station}}/left.png",
        right=f"{RENDERS}/{{station}}/right.png",
        cameras=f"{RENDERS}/{{station}}/cameras.json",
        # ground truth: only evaluation reads these
        cameras_gt=f"{RENDERS}/{{station}}/cameras_gt.json",
        left_depth_gt=f"{RENDERS}/{{station}}/left_depth_gt.npy",
        right_depth_gt=f"{RENDERS}/{{station}}/right_depth_gt.npy",
    params:
        folders=folders(world="input.world:1", plan="input.stations:1", renders="output.left:2"),
    log:
        f"{LOGS}/render/{{station}}.log",
    benchmark:
        f"{BENCH}/render/{{station}}.tsv"
    # Dr.Jit's LLVM backend uses every core it is given (--threads); the pixels do not
    # depend on how many. A profile's set-threads gives more (Snakemake caps a job at
    # --cores on one machine; on a cluster it is the job's cpus-per-task).
    threads: 2
    # Renders first: they take both cores, and what waits for them (calibrations, dense
    # maps: one core each) then fills the cores two at a time, where a render left for
    # last has one core idle beside the chain behind it.
    priority: 1
    resources:
        mem_mb=1500,
        runtime=5,
    shell:
        "colony render --config {input.config} {params.folders} --station {wildcards.station} --threads {threads} "
        "> {log} 2>&1"
