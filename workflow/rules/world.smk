rule world:
    input:
        config=stage_config("world"),
    output:
        world=f"{RESULTS}/world/world.json",
        mesh=f"{RESULTS}/world/mesh.ply",
        floorplan=f"{RESULTS}/world/floorplan_gt.json",
        occupancy=f"{RESULTS}/world/occupancy.npz",
        preview=f"{RESULTS}/world/preview.png",
        parts=directory(f"{RESULTS}/world/parts"),
        textures=directory(f"{RESULTS}/world/textures"),
    params:
        folders=folders(world="output.world:1"),
    log:
        f"{LOGS}/world.log",
    benchmark:
        f"{BENCH}/world.tsv"
    threads: 2  # textures two at a time (pipeline.world.TEXTURE_THREADS)
    resources:
        mem_mb=1500,
        runtime=5,
    shell:
        "colony world --config {input.config} {params.folders} > {log} 2>&1"
