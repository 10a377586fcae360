"""End to end: the tiny config through Snakemake produces the report."""

import os
import re
import subprocess
import sys
from pathlib import Path

from pipeline.io import read_json

from .conftest import REPO, TINY


def test_tiny_mission_through_snakemake(tmp_path):
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            "--snakefile",
            str(REPO / "Snakefile"),
            "--directory",
            str(tmp_path),
            "--configfile",
            str(TINY),
            "--cores",
            "2",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    html = (tmp_path / "reports" / "tiny" / "index.html").read_text()
    # every image the page refers to exists beside it
    sources = re.findall(r'src="([^"]+)"', html)
    assert len(sources) >= 2 + 4 * 2
    for src in sources:
        assert (tmp_path / "reports" / "tiny" / src).is_file(), src
    for stage in ("world", "render"):
        assert (
            read_json(tmp_path / "results" / "tiny" / "metrics" / f"{stage}.json")["stage"] == stage
        )
    for sid in ("s00", "s01"):
        assert (tmp_path / "renders" / "tiny" / sid / "cameras.json").is_file()
        assert (tmp_path / "results" / "tiny" / "benchmarks" / "render" / f"{sid}.tsv").is_file()
    assert "Stage timings" in html and "render/s00" in html
    # the report's headline number is the file's number
    render = read_json(tmp_path / "results" / "tiny" / "metrics" / "render.json")
    assert f"{render['backprojection_within_tolerance_min']:.4f}" in html
