# A study's own jobs: its record (the variants and what each shares), then its page from
# every variant's metrics (pipeline.study.write_report).
if STUDY is not None:

    rule study_record:
        output:
            f"results/{STUDY.name}/variants.json",
        params:
            sha1=hashlib.sha1(
                json.dumps(colony_study.variants_record(STUDY, SOURCES)).encode()
            ).hexdigest(),
        localrule: True
        run:
            with open(output[0], "w") as f:
                json.dump(colony_study.variants_record(STUDY, SOURCES), f, indent=1)

    rule study:
        input:
            record=rules.study_record.output[0],
            metrics=expand(
                f"{RESULTS}/metrics/{{stage}}.json", run=MISSIONS, stage=[*STAGES, "summary"]
            ),
            # what the jobs took, for the cost of the study against its variants run alone:
            # the summary's (which it does not read itself) and the report's too
            benchmarks=lambda wildcards: [
                f
                for run in MISSIONS
                for f in [
                    *benchmark_files(types.SimpleNamespace(run=run)),
                    *(f"{BENCH.format(run=run)}/{job}.tsv" for job in ("evaluate_summary", "report")),
                ]
            ],
            reports=expand("reports/{run}/index.html", run=MISSIONS),
        output:
            metrics=f"results/{STUDY.name}/metrics/study.json",
            html=f"reports/{STUDY.name}/index.html",
        log:
            f"results/{STUDY.name}/logs/study.log",
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        shell:
            "colony study --record {input.record} > {log} 2>&1"
