# Jobs shared between the missions of a study (pipeline.study.sources): a run's job whose
# stage config and inputs agree with an earlier run's is not run again; its outputs are
# copied from that run by a share_<rule> job. A mission on its own has no share rules.

if len(MISSIONS) > 1:
    READS = rule_reads()
    SOURCES = colony_study.sources(MISSIONS, READS)
    for _run in EXPLORING:  # its stations come from its maps: only its world may be shared
        SOURCES[_run] = {name: src if name == "world" else _run for name, src in SOURCES[_run].items()}
else:  # a mission: every job its own
    READS = {}
    SOURCES = {run: {r.name: run for r in workflow.rules} for run in MISSIONS}


for _name in READS:
    _shared = [run for run in MISSIONS if SOURCES[run][_name] != run]
    if not _shared:
        continue
    _rule = workflow.get_rule(_name)

    rule:
        name:
            f"share_{_name}"
        input:
            unpack(copy_from(_name)),
        output:
            **rule_outputs(_rule),
        log:
            plain_path(_rule.log[0]),
        benchmark:
            plain_path(_rule.benchmark)
        wildcard_constraints:
            run="|".join(re.escape(run) for run in _shared),
        params:
            rule=_name,
        localrule: True
        run:
            copy_outputs(input, output, log[0], SOURCES[wildcards.run][params.rule])

    workflow.ruleorder(f"share_{_name}", _name)
