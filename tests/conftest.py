import os
import shutil
from pathlib import Path

import pytest

from pipeline import config as config_mod
from pipeline.io import READ_LOG_ENV

REPO = Path(__file__).resolve().parent.parent
TINY = REPO / "configs" / "tiny.yaml"


@pytest.fixture(scope="session")
def tiny_cfg():
    return config_mod.load(TINY)


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory, tiny_cfg):
    """The tiny mission's world, plan and renders, built once in a scratch working directory."""
    from pipeline import plan, render, world

    work = tmp_path_factory.mktemp("tiny_run")
    old = os.getcwd()
    os.chdir(work)
    try:
        world.run(tiny_cfg)
        plan.run(tiny_cfg)
        for st in tiny_cfg.plan.stations:
            render.run(tiny_cfg, st.id)
    finally:
        os.chdir(old)
    return work


@pytest.fixture(scope="session")
def auction_study(tmp_path_factory):
    """configs/tiny_auction.yaml as a failure study of two variants in one workflow, run
    once: no robot lost (``tstudy-0lost``), and r2 lost at 20 s (``tstudy-1lost``), which is
    the shipped mission itself (its own ``failures``). Returns (working directory, the
    study file, the study's page)."""
    import yaml

    from pipeline import study

    work = tmp_path_factory.mktemp("auction_study")
    spec = {
        "study": "tstudy",
        "missions": [str(REPO / "configs" / "tiny_auction.yaml")],
        "variants": [
            {"name": "0lost", "failures.robots": []},
            {"name": "1lost", "failures.robots": [{"robot": "r2", "time": 20.0}]},
        ],
    }
    (work / "tstudy.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    old = os.getcwd()
    os.chdir(work)
    mp = pytest.MonkeyPatch()
    mp.setenv(READ_LOG_ENV, str(work / ".reads"))  # its jobs log what they read
    try:
        study.run_workflow(work / "tstudy.yaml", 2, "the auction study")
    finally:
        os.chdir(old)
        mp.undo()
    return work, work / "tstudy.yaml", work / "reports" / "tstudy" / "index.html"


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run a test in an empty working directory."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def copy_run(src: Path, dst: Path) -> None:
    for name in ("results", "renders"):
        if (src / name).exists():
            shutil.copytree(src / name, dst / name)
