"""The package's structure: stages independent of each other, above one shared layer."""

import ast

from .conftest import REPO

STAGES = {
    "world",
    "plan",
    "render",
    "calibrate",
    "sparse",
    "dense",
    "integrate",
    "floorplan",
    "measure",
    "query",
    "view",
    "export",
    "evaluate",
    "report",
}
#: what any stage may import from the package
SHARED = {"vision", "conventions", "io", "config"}


def _imports(path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.module == "pipeline":
                yield from (f"pipeline.{a.name}" for a in node.names)
            else:
                yield node.module
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def test_no_stage_imports_another_stage():
    root = REPO / "pipeline"
    crossings = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root)
        own = rel.parts[0] if len(rel.parts) > 1 else None
        if own not in STAGES | {"vision"}:
            continue
        for name in _imports(path):
            parts = name.split(".")
            if parts[0] == "pipeline" and len(parts) > 1 and parts[1] not in SHARED | {own}:
                crossings.append(f"{rel}: {name}")
    assert crossings == []


def test_the_shared_layer_imports_no_stage():
    for path in sorted((REPO / "pipeline" / "vision").rglob("*.py")):
        for name in _imports(path):
            parts = name.split(".")
            assert not (parts[0] == "pipeline" and len(parts) > 1 and parts[1] in STAGES), path


def test_estimators_name_no_ground_truth_file():
    """Only the simulator (plan, render), the evaluation and the report open GT files (the
    export writes only what the estimators made)."""
    estimators = sorted(STAGES - {"world", "plan", "render", "evaluate", "report"}) + ["vision"]
    for stage in estimators:
        for path in sorted((REPO / "pipeline" / stage).rglob("*.py")):
            text = path.read_text()
            for name in ("_gt.json", "_depth_gt", "truth=True", "gt_depth_path"):
                assert name not in text, f"{path.relative_to(REPO)} names {name}"


def test_only_the_simulator_reads_the_mount_errors():
    """``camera.mount_error`` sits in a section the estimators read (the nominal mount):
    with ``plan.seed`` it would let them redraw the mounts as built."""
    readers = sorted(
        str(p.relative_to(REPO))
        for p in (REPO / "pipeline").rglob("*.py")
        if "mount_error" in p.read_text()
    )
    assert readers == ["pipeline/config.py", "pipeline/plan/mounts.py"]
