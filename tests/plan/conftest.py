"""The plan tests' fixtures."""

import shutil

import pytest


@pytest.fixture
def tiny_world(tiny_run, tiny_cfg, tmp_path, monkeypatch):
    """The tiny mission's world alone, in a scratch working directory."""
    shutil.copytree(tiny_run / tiny_cfg.world_dir, tmp_path / tiny_cfg.world_dir)
    monkeypatch.chdir(tmp_path)
    return tmp_path
