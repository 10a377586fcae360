"""The workflow on a real SLURM: `make test-slurm` (scripts/slurm-single-node starts one).

Every job but the local ones (the stage configs, a study's copies) goes through sbatch,
each is in SLURM's accounting as completed, and the outputs are the local run's. Marked
``slurm``: `make test` leaves these out, `make test-slurm` runs only these.
"""

import re
import shutil
import subprocess
import sys

import pytest
import yaml

from pipeline.io import read_json

from .conftest import REPO, TINY
from .test_workflow import ENV, _differences, _without_timings, tiny_workflow  # noqa: F401

pytestmark = pytest.mark.slurm


@pytest.fixture(scope="module", autouse=True)
def cluster():
    """A SLURM that answers, with its colony partition (else the tests fail: asked for)."""
    if shutil.which("sinfo") is None:
        pytest.fail("no SLURM here: run `make test-slurm` (scripts/slurm-single-node start)")
    proc = subprocess.run(["sinfo", "-h", "-p", "colony", "-o", "%t"], capture_output=True)
    assert proc.returncode == 0 and proc.stdout.strip(), "the colony partition is not up"


def _through_slurm(workdir, configfile):
    """The workflow with the SLURM profile, status checks every few seconds (the plugin's
    40 s default suits a busy cluster, not a test)."""
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile")]
    cmd += ["--workflow-profile", str(REPO / "workflow" / "profiles" / "slurm")]
    cmd += ["--directory", str(workdir), "--configfile", str(configfile)]
    cmd += ["--slurm-init-seconds-before-status-checks", "3"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=1500)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stderr


def _accounted(log: str) -> None:
    """Every job that was not local went through sbatch and completed in sacct."""
    submitted = re.findall(r"has been submitted with SLURM jobid (\d+)", log)
    local = len(re.findall(r"^localrule \w+:", log, re.M))
    total = int(re.findall(r"(\d+) of \1 steps \(100%\) done", log)[-1])
    assert len(submitted) == total - local > 0
    proc = subprocess.run(
        ["sacct", "-n", "-X", "-P", "-o", "JobID,State", "-j", ",".join(submitted)],
        capture_output=True,
        text=True,
    )
    states = dict(line.split("|") for line in proc.stdout.split())
    assert sorted(states) == sorted(submitted) and set(states.values()) == {"COMPLETED"}


def _renamed(value, old, new):
    """A metrics record with one run's name (in its run key and its paths) as another's."""
    if isinstance(value, dict):
        return {k: _renamed(v, old, new) for k, v in value.items()}
    if isinstance(value, list):
        return [_renamed(v, old, new) for v in value]
    if isinstance(value, str):
        return new if value == old else value.replace(f"/{old}/", f"/{new}/")
    return value


def _same_metrics(local_run, slurm_run):
    """Every metrics file of the run through SLURM is the local run's (its run's name aside)."""
    names = sorted(p.name for p in (local_run / "metrics").glob("*.json"))
    assert len(names) >= 9
    assert names == sorted(p.name for p in (slurm_run / "metrics").glob("*.json"))
    for name in names:
        a = _without_timings(read_json(local_run / "metrics" / name))
        b = _without_timings(read_json(slurm_run / "metrics" / name))
        diff = _differences(a, _renamed(b, slurm_run.name, local_run.name))
        assert diff == [], (name, diff[:5])


def test_the_tiny_mission_through_slurm_is_the_local_run(tiny_workflow, tmp_path):  # noqa: F811
    log = _through_slurm(tmp_path, TINY)
    _accounted(log)
    _same_metrics(tiny_workflow / "results" / "tiny", tmp_path / "results" / "tiny")
    assert (tmp_path / "reports" / "tiny" / "index.html").is_file()


def test_a_two_variant_study_through_slurm(tiny_workflow, tmp_path):  # noqa: F811
    """Two floor-plan settings: everything before the floor plan is run once (the copies
    run locally), and the variant at the default setting is the local tiny run."""
    spec = tmp_path / "study.yaml"
    spec.write_text(
        yaml.safe_dump(
            {
                "study": "tslurm",
                "missions": [str(TINY)],
                "grid": {"floorplan.max_gap_m": [0.3, 0.5]},
            }
        )
    )
    log = _through_slurm(tmp_path, spec)
    _accounted(log)
    assert re.search(r"^localrule share_calibrate:", log, re.M)
    record = read_json(tmp_path / "results" / "tslurm" / "variants.json")
    assert {"render", "calibrate", "dense", "integrate"} <= set(
        record["variants"][1]["shared_from"]
    )
    _same_metrics(tiny_workflow / "results" / "tiny", tmp_path / "results" / "tslurm-00")
    assert (tmp_path / "reports" / "tslurm" / "index.html").is_file()
