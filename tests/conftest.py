import os
import shutil
from pathlib import Path

import pytest

from pipeline import config as config_mod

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
def auction_sweep(tmp_path_factory):
    """configs/tiny_auction.yaml as a failure sweep of two variants, run once: no robot lost,
    and r2 lost at 20 s, which is the shipped mission itself (its own ``failures``) under the
    run name ``tsweep-1failed``. Returns (working directory, the sweep's page)."""
    import yaml

    from pipeline import sweep

    work = tmp_path_factory.mktemp("auction_sweep")
    data = yaml.safe_load((REPO / "configs" / "tiny_auction.yaml").read_text())
    data["run"] = "tsweep"
    data["sweep"] = {"failed_robots": [[], ["r2"]], "failure_time": 20.0}
    (work / "tsweep.yaml").write_text(yaml.safe_dump(data))
    old = os.getcwd()
    os.chdir(work)
    try:
        page = sweep.run(config_mod.load(work / "tsweep.yaml"), cores=2)
    finally:
        os.chdir(old)
    return work, work / page


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run a test in an empty working directory."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def copy_run(src: Path, dst: Path) -> None:
    for name in ("results", "renders"):
        if (src / name).exists():
            shutil.copytree(src / name, dst / name)
