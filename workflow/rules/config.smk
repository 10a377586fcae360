# The run's config, once whole and once per stage (pipeline.config.STAGE_SECTIONS).
wildcard_constraints:
    run="|".join(re.escape(run) for run in MISSIONS),
    station=r"[A-Za-z0-9_.-]+",
    stage="|".join(["effective", *colony_config.STAGE_SECTIONS]),


# One job per stage config. The digest of its text is a param, so Snakemake reruns it (and
# so the stage reading it) when, and only when, that stage's sections change.
rule stage_config:
    output:
        f"{STAGE_CONFIGS}/{{stage}}.yaml",
    params:
        sha1=lambda wildcards: hashlib.sha1(
            stage_config_text(wildcards.run, wildcards.stage).encode()
        ).hexdigest(),
    log:
        f"{LOGS}/config/{{stage}}.log",
    localrule: True
    run:
        write_stage_config(wildcards.stage, output[0], log[0])
