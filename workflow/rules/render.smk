rule render:
    input:
        config=stage_config("render"),
        world=rules.world.output.world,
        parts=rules.world.output.parts,
        textures=rules.world.output.textures,
        stations=rules.plan.output.stations,
    output:
        left=f"{RENDERS}/{{station}}/left.png",
        right=f"{RENDERS}/{{station}}/right.png",
        left_depth=f"{RENDERS}/{{station}}/left_depth.npy",
        right_depth=f"{RENDERS}/{{station}}/right_depth.npy",
        cameras=f"{RENDERS}/{{station}}/cameras.json",
    log:
        f"{LOGS}/render/{{station}}.log",
    benchmark:
        f"{BENCH}/render/{{station}}.tsv"
    # Dr.Jit's LLVM backend uses every core it is given (--threads); the pixels do not
    # depend on how many.
    threads: workflow.cores
    resources:
        mem_mb=4000,
        runtime=60,
    shell:
        "colony render --config {input.config} --station {wildcards.station} --threads {threads} "
        "> {log} 2>&1"
