"""The evaluate stage's driver (what it does: `pipeline.evaluate`)."""

from __future__ import annotations

import logging
from pathlib import Path

from pipeline.config import Config
from pipeline.io import write_json

log = logging.getLogger(__name__)

STAGES = (
    "world",
    "plan",
    "render",
    "calibrate",
    "sparse",
    "dense",
    "integrate",
    "floorplan",
    "measure",
    "view",
    "explore",
    "summary",
)


def run(cfg: Config, stage: str) -> Path:
    """Compute the metrics of one stage and write ``metrics/<stage>.json``."""
    if stage == "world":
        from pipeline.evaluate.world import world_metrics as compute
    elif stage == "plan":
        from pipeline.evaluate.plan import plan_metrics as compute
    elif stage == "render":
        from pipeline.evaluate.render import render_metrics as compute
    elif stage == "calibrate":
        from pipeline.evaluate.calibrate import calibrate_metrics as compute
    elif stage == "sparse":
        from pipeline.evaluate.sparse import sparse_metrics as compute
    elif stage == "dense":
        from pipeline.evaluate.dense import dense_metrics as compute
    elif stage == "integrate":
        from pipeline.evaluate.integrate import integrate_metrics as compute
    elif stage == "floorplan":
        from pipeline.evaluate.floorplan import floorplan_metrics as compute
    elif stage == "measure":
        from pipeline.evaluate.measure import measure_metrics as compute
    elif stage == "view":
        from pipeline.evaluate.view import view_metrics as compute
    elif stage == "explore":
        from pipeline.evaluate.explore import explore_metrics as compute
    elif stage == "summary":
        from pipeline.evaluate.summary import summary_metrics as compute
    else:
        raise ValueError(f"unknown stage {stage!r}; expected one of {STAGES}")
    metrics = compute(cfg)
    out = cfg.metrics_dir / f"{stage}.json"
    write_json(out, {"stage": stage, "run": cfg.run, **metrics})
    log.info("evaluate %s: wrote %s", stage, out)
    return out
