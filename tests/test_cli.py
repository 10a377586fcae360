"""The `colony` command as installed: non-editable, from another directory."""

import os
import shutil
import subprocess
import sys

import pytest
import yaml

from pipeline import config as config_mod
from pipeline.cli import build_parser

from .conftest import REPO, TINY


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The package built and installed (not editable) into a folder of its own."""
    target = tmp_path_factory.mktemp("installed")
    source = tmp_path_factory.mktemp("source")  # setuptools builds in the source tree
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    shutil.copytree(
        REPO / "pipeline", source / "pipeline", ignore=shutil.ignore_patterns("__pycache__")
    )
    cmd = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation"]
    proc = subprocess.run(
        [*cmd, "--target", str(target), str(source)], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return target


def _colony(installed, cwd, *args):
    env = {**os.environ, "PYTHONPATH": str(installed)}
    code = "import sys; from pipeline.cli import main; sys.exit(main())"
    return subprocess.run(
        [sys.executable, "-c", code, *args], cwd=cwd, env=env, capture_output=True, text=True
    )


def test_the_installed_package_runs_a_stage_from_any_directory(installed, tmp_path):
    probe = _colony(installed, tmp_path, "--version")
    assert probe.returncode == 0 and probe.stdout.startswith("colony ")
    where = subprocess.run(
        [sys.executable, "-c", "import pipeline; print(pipeline.__file__)"],
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(installed)},
        capture_output=True,
        text=True,
    )
    assert where.stdout.startswith(str(installed))  # not the checkout
    assert (installed / "pipeline" / "config.schema.yaml").is_file()
    work = tmp_path / "work"
    work.mkdir()
    proc = _colony(installed, tmp_path, "world", "--config", str(TINY), "--workdir", "work")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (work / "results" / "tiny" / "world" / "world.json").is_file()
    assert not (tmp_path / "results").exists()  # outputs go to --workdir, nowhere else
    assert f"working in {work}" in proc.stderr


def test_verbose_goes_before_or_after_the_stage():
    parser = build_parser()
    for argv in (["-v", "world", "--config", "x"], ["world", "-v", "--config", "x"]):
        assert parser.parse_args(argv).verbose
    assert not parser.parse_args(["world", "--config", "x"]).verbose


def test_each_stage_help_names_what_it_reads_and_writes(capsys):
    parser = build_parser()
    for stage in ("world", "plan", "render", "calibrate", "dense", "integrate", "report"):
        with pytest.raises(SystemExit):
            parser.parse_args([stage, "--help"])
        out = capsys.readouterr().out
        assert "reads:" in out and "writes:" in out, stage


def test_a_missing_workdir_is_a_clear_error(tmp_path, capsys):
    from pipeline.cli import main

    assert main(["world", "--config", str(TINY), "--workdir", str(tmp_path / "nope")]) == 2
    assert "--workdir" in capsys.readouterr().err
    assert not (tmp_path / "nope").exists()


def test_a_stage_config_holds_only_its_sections(tmp_path):
    effective = config_mod.validate(yaml.safe_load(TINY.read_text()))
    path = tmp_path / "floorplan.yaml"
    path.write_text(config_mod.dump(config_mod.stage_config(effective, "floorplan")))
    cfg = config_mod.load(path)
    assert cfg.floorplan.band_m == "auto"
    with pytest.raises(config_mod.ConfigError, match=r"world\.seed: this config holds only"):
        cfg.world.seed  # noqa: B018
    # the same config gives the same text, whatever order its keys came in
    shuffled = dict(reversed(list(effective.items())))
    assert config_mod.dump(shuffled) == config_mod.dump(effective)


def test_every_stage_reads_only_sections_that_exist():
    for stage, sections in config_mod.STAGE_SECTIONS.items():
        assert set(sections) <= set(config_mod.SECTIONS), stage


def test_a_stage_reads_and_writes_the_folders_it_is_given(tiny_run, tmp_path, monkeypatch):
    import shutil as sh

    from pipeline import cli

    sh.copytree(tiny_run / "renders" / "tiny", tmp_path / "my_renders")
    monkeypatch.chdir(tmp_path)
    argv = ["calibrate", "--config", str(TINY), "--station", "s00"]
    assert cli.main([*argv, "--renders", "my_renders", "--pairs", "my_pairs"]) == 0
    assert (tmp_path / "my_pairs" / "s00" / "calib.json").is_file()
    assert not (tmp_path / "results").exists() and not (tmp_path / "renders").exists()


def test_opencv_keeps_to_the_threads_snakemake_gives_the_job(tmp_path):
    """Snakemake sets OMP_NUM_THREADS to a job's threads; OpenCV's own pool must follow it."""
    code = (
        "import cv2; from pipeline.cli import main; "
        f"main(['world', '--config', {str(tmp_path / 'none.yaml')!r}]); print(cv2.getNumThreads())"
    )
    for threads in ("1", "3"):
        env = {**os.environ, "OMP_NUM_THREADS": threads}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        assert out.stdout.strip() == threads, out.stderr[-1000:]
