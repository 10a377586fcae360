# Exploration in rounds (plan.explore.rounds > 1; pipeline.plan.explore): each round's plan
# is a checkpoint, so a round's stations are rendered only once it is planned. Round k's
# plan (every station so far) reads round k-1's map and floor plan, which integrate every
# station of round k-1's plan; the mission's plan (results/<run>/plan) is the plan of the
# round that ended the exploration, and everything after it runs as for any mission.
# Missions that do not explore have none of these rules.
if EXPLORING:

    checkpoint plan_round:
        input:
            unpack(previous_round),
            config=stage_config("plan"),
            world=rules.world.output.world,
            occupancy=rules.world.output.occupancy,
        output:
            stations=f"{ROUND}/plan/stations.json",
            stations_gt=f"{ROUND}/plan/stations_gt.json",
            plan=f"{ROUND}/plan/plan.json",
            state=f"{ROUND}/plan/mission.npz",
        params:
            folders=folders(world="input.world:1", plan="output.plan:1"),
            previous=lambda wildcards, input: (
                f"--previous {os.path.dirname(os.path.dirname(input.previous_plan))}"
                if int(wildcards.round) > 0
                else ""
            ),
        wildcard_constraints:
            run="|".join(re.escape(run) for run in EXPLORING),
            round=r"\d+",
        log:
            f"{LOGS}/rounds/{{round}}/plan.log",
        benchmark:
            f"{BENCH}/rounds/{{round}}/plan.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        shell:
            "colony plan --config {input.config} {params.folders} --round {wildcards.round} "
            "{params.previous} > {log} 2>&1"

    rule integrate_round:
        input:
            config=stage_config("integrate"),
            plan=f"{ROUND}/plan/plan.json",
            stations=f"{ROUND}/plan/stations.json",
            calib=round_station_files(f"{RESULTS}/pairs/{{station}}/calib.json"),
            clouds=round_station_files(f"{RESULTS}/pairs/{{station}}/dense.ply"),
            dense=round_station_files(f"{RESULTS}/pairs/{{station}}/dense.json"),
            left=round_station_files(f"{RENDERS}/{{station}}/left.png"),
            right=round_station_files(f"{RENDERS}/{{station}}/right.png"),
            cameras=round_station_files(f"{RENDERS}/{{station}}/cameras.json"),
        output:
            graph=f"{ROUND}/map/posegraph.g2o",
            poses=f"{ROUND}/map/poses.json",
            cloud=f"{ROUND}/map/global.ply",
            info=f"{ROUND}/map/integrate.json",
        params:
            folders=folders(plan="input.plan:1", renders="input.cameras:2", pairs="input.calib:2", map="output.info:1"),
        wildcard_constraints:
            run="|".join(re.escape(run) for run in EXPLORING),
            round=r"\d+",
        log:
            f"{LOGS}/rounds/{{round}}/integrate.log",
        benchmark:
            f"{BENCH}/rounds/{{round}}/integrate.tsv"
        threads: 2  # the stations' SIFT two at a time (pipeline.integrate.maps.THREADS)
        resources:
            mem_mb=1000,
            runtime=5,
        shell:
            "colony integrate --config {input.config} {params.folders} > {log} 2>&1"

    rule floorplan_round:
        input:
            config=stage_config("floorplan"),
            cloud=rules.integrate_round.output.cloud,
            info=rules.integrate_round.output.info,
            poses=rules.integrate_round.output.poses,
        output:
            plan=f"{ROUND}/floorplan/floorplan.json",
            svg=f"{ROUND}/floorplan/floorplan.svg",
            occupancy=f"{ROUND}/floorplan/occupancy.npz",
            image=f"{ROUND}/floorplan/occupancy.png",
            traversable=f"{ROUND}/floorplan/traversable.npz",
            traversable_image=f"{ROUND}/floorplan/traversable.png",
        params:
            folders=folders(map="input.info:1", floorplan="output.plan:1"),
        wildcard_constraints:
            run="|".join(re.escape(run) for run in EXPLORING),
            round=r"\d+",
        log:
            f"{LOGS}/rounds/{{round}}/floorplan.log",
        benchmark:
            f"{BENCH}/rounds/{{round}}/floorplan.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        shell:
            "colony floorplan --config {input.config} {params.folders} > {log} 2>&1"

    # The mission's plan: the last round's, every station of the exploration.
    checkpoint explore_plan:
        input:
            unpack(last_round_plan),
        output:
            stations=rules.plan.output.stations,
            stations_gt=rules.plan.output.stations_gt,
            plan=rules.plan.output.plan,
        wildcard_constraints:
            run="|".join(re.escape(run) for run in EXPLORING),
        log:
            f"{LOGS}/plan.log",
        benchmark:
            f"{BENCH}/plan.tsv"
        localrule: True
        run:
            copy_outputs(input, output, log[0], input.plan, note="the exploration's plan, from")

    ruleorder: explore_plan > plan
