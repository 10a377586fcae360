"""End to end: the tiny config through Snakemake produces the report."""

import base64
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from pipeline import config as config_mod
from pipeline.io import READ_LOG_ENV, read_json

from .conftest import REPO, TINY

ENV = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}


def _snakemake(workdir, *configfiles, cores=2, extra=(), env=None):
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            "--snakefile",
            str(REPO / "Snakefile"),
            "--workflow-profile",
            str(REPO / "workflow" / "profiles" / "default"),
            "--directory",
            str(workdir),
            "--configfile",
            *map(str, configfiles),
            "--cores",
            str(cores),
            *extra,
        ],
        capture_output=True,
        text=True,
        env={**ENV, **(env or {})},
        timeout=900,
    )


def _planned_jobs(workdir, *configfiles, extra=()):
    """The jobs a dry run would run: {rule: count}."""
    proc = _snakemake(workdir, *configfiles, extra=("--dry-run", *extra))
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout + proc.stderr
    if "Job stats:" not in out:
        assert "Nothing to be done" in out, out[-3000:]
        return {}
    stats = out.split("Job stats:", 1)[1].split("total", 1)[0]
    return {m[0]: int(m[1]) for m in re.findall(r"^(\w+)\s+(\d+)$", stats, re.M)}


@pytest.fixture(scope="module")
def tiny_workflow(tmp_path_factory):
    """The tiny mission run through Snakemake once, in a scratch directory.

    Each ``colony`` process logs the files it read into ``.reads/``
    (`test_every_job_reads_only_what_it_declares`).
    """
    work = tmp_path_factory.mktemp("tiny_workflow")
    proc = _snakemake(work, TINY, env={READ_LOG_ENV: str(work / ".reads")})
    assert proc.returncode == 0, proc.stderr[-3000:]
    return work


STATIONS = ("s00", "s01", "s02", "s03")


def _untimed(scorecard: list[dict]) -> list[dict]:
    """The scorecard less its runtime row: speed is the benchmarks' business, and a test
    run beside other work would miss it."""
    return [r for r in scorecard if r.get("stage") != "all"]


def _without_timings(value):
    """A metrics record without its wall-clock times and memory use, the one thing a rerun
    may change (the summary's runtime row, the verdict counts that include it, and the
    job table among them)."""
    if isinstance(value, dict) and value.get("stage") == "all":
        return {}  # the scorecard's mission runtime
    if isinstance(value, dict):
        timed = ("wall_clock_s", "benchmarks", "targets_met", "targets_missed")
        keep = [k for k in value if "seconds" not in k and k not in timed]
        return {k: _without_timings(value[k]) for k in keep}
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


def _differences(a, b, where=""):
    """Paths where two metrics records differ; floats may differ in their last digits
    (1e-9 relative: Open3D's ICP sums over its threads in an order of their own,
    measured 1.5e-14 on the tiny mission's ICP edge), anything else must be equal."""
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return [f"{where}: keys {sorted(a.keys() ^ b.keys())}"]
        return [d for k in a for d in _differences(a[k], b[k], f"{where}/{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} vs {len(b)} items"]
        return [
            d
            for i, (x, y) in enumerate(zip(a, b, strict=True))
            for d in _differences(x, y, f"{where}[{i}]")
        ]
    if isinstance(a, float) and isinstance(b, float):
        return [] if a == pytest.approx(b, rel=1e-9, abs=1e-12) else [f"{where}: {a} vs {b}"]
    return [] if a == b else [f"{where}: {a!r} vs {b!r}"]


def test_an_edit_of_one_section_reruns_only_the_stages_that_read_it(tiny_workflow, tmp_path):
    assert _planned_jobs(tiny_workflow, TINY) == {}  # the finished run is up to date
    override = tmp_path / "override.yaml"
    override.write_text("floorplan:\n  min_points: 30\n")
    jobs = _planned_jobs(tiny_workflow, TINY, override)
    # the floor plan's config and the whole effective config (the report shows it); what
    # reads the floor plan (the objects cut beside its walls, the exports, the last
    # round's wall F1 in the exploration's scores); the summary's scorecard holds their
    # scores
    assert jobs == {
        "stage_config": 2,
        "floorplan": 1,
        "measure": 1,
        "export": 1,
        "evaluate_floorplan": 1,
        "evaluate_explore": 1,
        "evaluate_measure": 1,
        "evaluate_summary": 1,
        "report": 1,
        "all": 1,
    }
    # the same edit on the command line, typed as in a file
    extra = ("--config", 'floorplan={"min_points": 30}')
    assert _planned_jobs(tiny_workflow, TINY, extra=extra) == jobs


def test_the_workflow_runs_the_merged_config(tiny_workflow, tmp_path):
    """Later files and --config override earlier ones, for the stages too (they read the
    run's effective config, not the last file)."""
    jobs = _planned_jobs(tiny_workflow, TINY, extra=("--config", "run=tiny_renamed"))
    assert jobs["world"] == 1 and jobs["stage_config"] >= 10  # a new run, from scratch
    bad = tmp_path / "bad.yaml"
    bad.write_text("world:\n  room_width: [4.0, 3.5]\n")
    proc = _snakemake(tiny_workflow, TINY, bad, extra=("--dry-run",))
    assert proc.returncode != 0
    assert "colony: config error: " in proc.stderr
    assert "world.room_width: minimum 4.0 exceeds maximum 3.5" in proc.stderr
    assert f"{TINY} + {bad}" in proc.stderr  # the files it came from
    effective = read_json_yaml(tiny_workflow / "results" / "tiny" / "config" / "effective.yaml")
    assert effective["world"]["seed"] == 7 and effective["failures"]["robots"] == []
    part = read_json_yaml(tiny_workflow / "results" / "tiny" / "config" / "floorplan.yaml")
    assert set(part) == {"run", "sections", "floorplan"}


def read_json_yaml(path):
    return yaml.safe_load(Path(path).read_text())


GT_FILES = ("plan/stations_gt.json",)
STAGE_OUTPUTS = (
    "pairs/{s}/calib.json",
    "pairs/{s}/matches.npz",
    "pairs/{s}/sparse.json",
    "pairs/{s}/sparse.npz",
    "pairs/{s}/dense.json",
    "pairs/{s}/depth.npy",
)


def test_the_estimators_never_open_ground_truth(tiny_workflow, tmp_path):
    """Every GT file of a finished run deleted, calibrate through floorplan rerun by hand:
    the same outputs."""
    shutil.copytree(tiny_workflow / "results", tmp_path / "results")
    shutil.copytree(tiny_workflow / "renders", tmp_path / "renders")
    run, renders = tmp_path / "results" / "tiny", tmp_path / "renders" / "tiny"
    shutil.rmtree(run / "world")  # the building itself: mesh, parts, GT floor plan
    (run / "plan" / "stations_gt.json").unlink()
    gt = [*renders.glob("*/cameras_gt.json"), *renders.glob("*/*_depth_gt.npy")]
    assert len(gt) == 3 * len(STATIONS)
    for path in gt:
        path.unlink()
    for path in (*run.glob("pairs/*/*"), *run.glob("map/*"), *run.glob("floorplan/*")):
        path.unlink()

    def colony(stage, *args):
        config = run / "config" / f"{stage}.yaml"
        cmd = ["colony", stage, "--config", str(config), *args]
        proc = subprocess.run(cmd, cwd=tmp_path, env=ENV, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr[-2000:]

    for sid in STATIONS:
        for stage in ("calibrate", "sparse", "dense"):
            colony(stage, "--station", sid)
    colony("integrate")
    colony("floorplan")
    colony("export")
    before = tiny_workflow / "results" / "tiny"
    for pattern in STAGE_OUTPUTS:
        for sid in STATIONS:
            name = pattern.format(s=sid)
            a, b = before / name, run / name
            if name.endswith(".json"):
                diff = _differences(_without_timings(read_json(a)), _without_timings(read_json(b)))
                assert diff == [], (name, diff[:5])
            elif name.endswith(".npy"):
                assert np.array_equal(np.load(a), np.load(b)), name
            else:
                with np.load(a) as x, np.load(b) as y:
                    assert x.files == y.files and all(np.array_equal(x[k], y[k]) for k in x), name
    names = ("map/poses.json", "map/integrate.json", "floorplan/floorplan.json")
    for name in (*names, "export/export.json", "export/floorplan.geojson"):
        diff = _differences(
            _without_timings(read_json(before / name)), _without_timings(read_json(run / name))
        )
        assert diff == [], (name, diff[:5])
    with (
        np.load(before / "floorplan/traversable.npz") as x,
        np.load(run / "floorplan/traversable.npz") as y,
    ):
        assert all(np.array_equal(x[k], y[k]) for k in x.files)


def _storage_paths_off(value, local):
    """A metrics record with the storage plugin's local folder taken out of its paths."""
    if isinstance(value, dict):
        return {k: _storage_paths_off(v, local) for k, v in value.items()}
    if isinstance(value, list):
        return [_storage_paths_off(v, local) for v in value]
    return value.replace(local, "") if isinstance(value, str) else value


def test_a_rerun_through_a_storage_plugin_reproduces_every_metric(tiny_workflow, tmp_path):
    """The tiny mission again from scratch, every file kept in a storage plugin's store.

    Snakemake's fs plugin with no shared file system: a job finds local copies of its
    declared inputs and of those a pending job still declares, and its outputs go to the
    store, so a stage reading an undeclared file fails unless a later job happens to
    declare it (docs/DESIGN.md). One core instead of two, so other jobs run in another
    order and none beside another (whose copies it could read).
    """
    store = tmp_path / "store"
    extra = (
        "--default-storage-provider",
        "fs",
        "--default-storage-prefix",
        str(store),
        "--shared-fs-usage",
        "none",
    )
    proc = _snakemake(tmp_path / "work", TINY, cores=1, extra=extra)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    assert not (tmp_path / "work" / "results" / "tiny" / "metrics").exists()
    local = f".snakemake/storage/fs/{str(store).lstrip('/')}/"
    first = sorted((tiny_workflow / "results" / "tiny" / "metrics").glob("*.json"))
    assert len(first) >= 8
    for path in first:
        again = _storage_paths_off(
            read_json(store / "results" / "tiny" / "metrics" / path.name), local
        )
        diff = _differences(_without_timings(read_json(path)), _without_timings(again))
        assert diff == [], (path.name, diff[:5])
    for sid in STATIONS:
        for side in ("left", "right"):
            a = (tiny_workflow / "renders" / "tiny" / sid / f"{side}.png").read_bytes()
            assert a == (store / "renders" / "tiny" / sid / f"{side}.png").read_bytes()
    assert (store / "reports" / "tiny" / "index.html").is_file()


def test_the_tiny_mission_keeps_its_quality(tiny_workflow):
    """Floors under the tiny mission's scores, so a change that breaks a stage's accuracy
    fails here rather than only in a full run (measured 2026-12-16: 4/4 calibrated, ATE
    0.040 m = 0.64 of odometry's, map F1 0.75, wall F1 0.35, dense completeness 0.79).
    Renders are a function of the config, so these move only when the code does."""
    metrics = tiny_workflow / "results" / "tiny" / "metrics"
    calib = read_json(metrics / "calibrate.json")
    assert calib["num_ok"] >= 3 and calib["rotation_error_deg_median"] < 0.5
    integ = read_json(metrics / "integrate.json")
    assert integ["status"] == "ok" and integ["ate_ratio"] < 0.9 and integ["map_f1_10cm"] > 0.6
    plan = read_json(metrics / "floorplan.json")
    assert plan["status"] == "ok" and plan["wall_f1_10cm"] > 0.25
    dense = read_json(metrics / "dense.json")
    assert dense["completeness"] > 0.6 and dense["completeness_min"] > 0.5
    # measured 2026-12-24: 1 of 6 pieces found; pixel distances 9.5 mm off (median), 71 %
    # within twice their std
    measure = read_json(metrics / "measure.json")
    assert measure["num_found"] >= 1 and measure["distances"]["error_median_m"] < 0.03
    assert measure["distances"]["within_2sigma_share"] > 0.5
    # views, measured 2026-12-24: the four stations see few of the walls, so most random
    # viewpoints look at unmapped ones (median covered 0.08); the best covered 0.85, PSNR
    # 25.4 dB, SSIM 0.48, depth error 47 mm
    view = read_json(metrics / "view.json")
    assert view["status"] == "ok" and view["num_views"] == 6
    best = max(view["views"], key=lambda v: v["covered_share"])
    assert best["covered_share"] > 0.5 and best["depth_error_median_m"] < 0.1
    assert best["psnr_db"] > 20 and best["ssim"] > 0.3
    # judged by its own targets (configs/tiny.yaml), every one met
    summary = read_json(metrics / "summary.json")
    missed = [r["quantity"] for r in _untimed(summary["scorecard"]) if r["ok"] is False]
    assert missed == [] and sum(r["ok"] is True for r in _untimed(summary["scorecard"])) >= 10
    assert summary["wall_clock_s"] > 0 and len(summary["benchmarks"]) > 20


def bench_json(workdir, module, *args):
    """What ``python -m module args`` prints in ``workdir``, read as YAML (JSON is YAML)."""
    proc = subprocess.run(
        [sys.executable, "-m", module, *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        env={**ENV, "PYTHONPATH": str(REPO)},
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return yaml.safe_load(proc.stdout)


def test_the_dense_rerun_reproduces_the_run_and_leaves_it_alone(tiny_workflow):
    """`python -m bench.dense_rerun` with the run's own settings gives the run's dense
    metrics; another setting gives others; the run's files are untouched."""
    depth = tiny_workflow / "results" / "tiny" / "pairs" / "s00" / "depth.npy"
    before = depth.read_bytes()

    def rerun(*args):
        return bench_json(tiny_workflow, "bench.dense_rerun", "tiny", *args)

    own = read_json(tiny_workflow / "results" / "tiny" / "metrics" / "dense.json")
    same = rerun()
    assert same["mission"]["completeness"] == pytest.approx(own["completeness"], rel=1e-9)
    off = rerun("--set", "plane_sweep=false")
    assert off["dense"]["plane_sweep"] is False
    assert all(s["pixels_plane_sweep"] is None for s in off["stations"].values())
    assert off["mission"]["completeness"] != same["mission"]["completeness"]
    assert depth.read_bytes() == before
    bad = subprocess.run(
        [sys.executable, "-m", "bench.dense_rerun", "tiny", "--set", "nope=1"],
        cwd=tiny_workflow,
        capture_output=True,
        text=True,
        env={**ENV, "PYTHONPATH": str(REPO)},
    )
    assert bad.returncode != 0 and "nope" in bad.stderr


def test_the_refinement_by_iterations_reproduces_the_calibration(tiny_workflow):
    """`python -m bench.refine_iterations` refines each pair's features' pose again: with
    the run's own number of iterations it gives the run's calibrated rotation (the floor's
    scale does not turn it); the run's files are untouched."""
    run = tiny_workflow / "results" / "tiny"
    calib = run / "pairs" / "s00" / "calib.json"
    before = calib.read_bytes()
    args = ("tiny", "s00", "--iterations", "3")
    out = bench_json(tiny_workflow, "bench.refine_iterations", *args)["s00"]
    assert [r["iterations"] for r in out["refined"]] == [1, 2, 3]
    assert all(r["ran"] <= r["iterations"] for r in out["refined"])
    n = config_mod.load(run / "config" / "effective.yaml").calibrate.dense_refine_iterations
    own = next(
        s for s in read_json(run / "metrics" / "calibrate.json")["stations"] if s["id"] == "s00"
    )
    refined = out["refined"][n - 1]
    assert refined["rotation_error_deg"] == pytest.approx(
        own["methods"]["colony"]["rotation_error_deg"], abs=2e-4
    )
    assert calib.read_bytes() == before


def test_tiny_mission_through_snakemake(tiny_workflow):
    tmp_path = tiny_workflow
    html = (tmp_path / "reports" / "tiny" / "index.html").read_text()
    # every image the page refers to exists beside it
    sources = re.findall(r'src="([^"]+)"', html)
    assert len(sources) >= 2 + 4
    for src in sources:
        assert (tmp_path / "reports" / "tiny" / src).is_file(), src
    for stage in ("world", "render"):
        assert (
            read_json(tmp_path / "results" / "tiny" / "metrics" / f"{stage}.json")["stage"] == stage
        )
    for sid in ("s00", "s01"):
        assert (tmp_path / "renders" / "tiny" / sid / "cameras.json").is_file()
        assert (tmp_path / "results" / "tiny" / "benchmarks" / "render" / f"{sid}.tsv").is_file()
    assert "Stage timings" in html and "render/s00" in html and "Scorecard" in html
    for sid in ("s00", "s01"):  # a page per station, every image beside it
        page = tmp_path / "reports" / "tiny" / "stations" / f"{sid}.html"
        text = page.read_text()
        assert f"Station {sid}" in text and f'href="stations/{sid}.html"' in html
        for src in re.findall(r'src="([^"]+)"', text):
            assert (page.parent / src).is_file(), src
    # the report's headline number is the file's number
    render = read_json(tmp_path / "results" / "tiny" / "metrics" / "render.json")
    assert f"{render['backprojection_within_tolerance_min']:.4f}" in html
    # integration: hand-placed stations have absolute priors, no odometry chain
    run = tmp_path / "results" / "tiny"
    info = read_json(run / "map" / "integrate.json")
    poses = read_json(run / "map" / "poses.json")
    calibrated = [
        sid for sid in STATIONS if read_json(run / "pairs" / sid / "calib.json")["status"] == "ok"
    ]
    assert sorted(poses["views"]) == sorted(
        f"{s}/{side}" for s in calibrated for side in ("left", "right")
    )
    assert info["status"] == "ok" and "odometry" not in info["factors"]
    assert info["factors"]["pair"] == len(calibrated)
    metrics = read_json(run / "metrics" / "integrate.json")
    assert "Map integration" in html and f"{metrics['map_f1_10cm']:.3f}" in html
    assert (tmp_path / "reports" / "tiny" / "assets" / "plotly.min.js").is_file() == bool(
        metrics["map"]["num_map_points"]
    )
    plan = read_json(run / "floorplan" / "floorplan.json")
    assert set(plan) >= {"schema", "walls", "doors", "rooms", "status"}
    assert (run / "floorplan" / "floorplan.svg").read_text().startswith("<svg")
    fp = read_json(run / "metrics" / "floorplan.json")
    assert "Floor plan" in html and f"{fp['wall_f1_10cm']:.3f}" in html
    views = read_json(run / "metrics" / "view.json")
    assert "Views from where no robot stood" in html and f"{views['psnr_median']:.1f} dB" in html
    for v in views["views"]:  # each view beside its GT
        assert (
            f"assets/views/{v['id']}_render.png" in html
            and f"assets/views/{v['id']}_gt.png" in html
        )
    assert (tmp_path / "reports" / "tiny" / "assets" / "floorplan_overlay.png").is_file()
    # the page in a real browser: everything loads, nothing complains
    shot = tmp_path / "reports" / "tiny" / "screenshot.png"
    n, missing, plotly, problems = check_in_browser(
        tmp_path / "reports" / "tiny" / "index.html", shot
    )
    assert n == len([s for s in sources if not s.endswith(".js")])
    assert missing == [] and problems == []
    assert plotly == (2 if metrics["map"]["num_map_points"] else 0)  # the 3-D view drew
    assert shot.stat().st_size > 10000


MISSING_IMAGES = (
    "Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))"
    ".map(i => i.getAttribute('src'))"
)


#: the traces the 3-D view drew (the GT mesh and the map: 2), 0 without the view or Plotly
THREE_D_TRACES = (
    "(typeof Plotly !== 'undefined' && document.getElementById('map3d'))"
    " ? document.getElementById('map3d').data.length : 0"
)


def check_in_browser(page, screenshot):
    """Open a report in headless Chromium: images and scripts load, no console errors."""
    from .browser import Browser

    b = Browser()
    try:
        b.open(page)
        missing = b.evaluate(MISSING_IMAGES)
        plotly = b.evaluate(THREE_D_TRACES)
        problems = b.problems()  # a script that does not load is a failed load here
        n_images = b.evaluate("document.images.length")
        b.screenshot(screenshot)
    finally:
        b.close()
    return n_images, missing, plotly, problems


def test_the_browser_check_sees_a_broken_page(tmp_path):
    page = tmp_path / "broken.html"
    page.write_text(
        '<html><body><img src="missing.png"><script src="gone.js"></script>'
        "<script>console.error('boom')</script></body></html>"
    )
    n, missing, plotly, problems = check_in_browser(page, tmp_path / "shot.png")
    assert n == 1 and missing == ["missing.png"] and not plotly
    assert any("boom" in p for p in problems)
    assert sum("ERR_FILE_NOT_FOUND" in p for p in problems) >= 2  # the image and the script
    assert (tmp_path / "shot.png").stat().st_size > 0


def test_every_study_job_reads_only_what_it_declares(auction_study):
    """A study's jobs too: those a variant runs itself read only what they declare (the
    jobs it copies from another variant, `share_<rule>`, run no ``colony``)."""
    _assert_reads_declared(auction_study[0])


def test_auctioned_stations_fan_out_to_renders(auction_study):
    """configs/tiny_auction.yaml run to its report: the failure study's variant that loses
    r2 at 20 s is that config under another run name (shared, so the suite runs it once)."""
    tmp_path, _, _ = auction_study
    variant = read_json_yaml(tmp_path / "results" / "tstudy-1lost" / "config" / "effective.yaml")
    shipped = config_mod.validate(
        yaml.safe_load((REPO / "configs" / "tiny_auction.yaml").read_text())
    )
    assert {**variant, "run": "tiny_auction"} == shipped
    run = tmp_path / "results" / "tstudy-1lost"
    stations = read_json(run / "plan" / "stations.json")["stations"]
    assert len(stations) >= 2
    for st in stations:  # the checkpoint rendered exactly the planned stations
        assert (tmp_path / "renders" / "tstudy-1lost" / st["id"] / "cameras.json").is_file()
    plan = read_json(run / "metrics" / "plan.json")
    assert plan["num_failures"] == 1 and plan["num_tasks_done"] == plan["num_tasks"]
    info = read_json(run / "map" / "integrate.json")
    assert info["status"] == "ok"  # auction missions chain each robot's viewpoints by odometry
    assert info["factors"]["prior"] == len(read_json(run / "plan" / "plan.json")["robots"])
    assert info["factors"]["odometry"] >= 1
    # quality floors (measured 2026-12-16: 8/9 calibrated, ATE 0.75 of odometry's, map F1
    # 0.73, wall F1 0.66, dense completeness 0.74)
    metrics = run / "metrics"
    assert read_json(metrics / "calibrate.json")["num_ok"] >= 6
    integ = read_json(metrics / "integrate.json")
    assert integ["ate_ratio"] < 0.9 and integ["map_f1_10cm"] > 0.6
    floorplan = read_json(metrics / "floorplan.json")
    assert floorplan["status"] == "ok" and floorplan["wall_f1_10cm"] > 0.5
    assert read_json(metrics / "dense.json")["completeness"] > 0.6
    summary = read_json(metrics / "summary.json")
    assert [r["quantity"] for r in _untimed(summary["scorecard"]) if r["ok"] is False] == []
    html = (tmp_path / "reports" / "tstudy-1lost" / "index.html").read_text()
    assert (
        "assets/tours.png" in html
        and (tmp_path / "reports" / "tstudy-1lost" / "assets" / "tours.png").is_file()
    )


def test_a_planning_only_mission_runs_to_its_report(tmp_path):
    """The paper's kind of run on the tiny world: cities only, a hidden room, no stations."""
    cfg = yaml.safe_load((REPO / "configs" / "tiny_auction.yaml").read_text())
    cfg["run"] = "tiny_market"
    cfg["plan"].update(generate_stations=False, cities=4, hidden_rooms=["room1"], hidden_cities=3)
    cfg["failures"] = {"robots": []}
    config = tmp_path / "tiny_market.yaml"
    config.write_text(yaml.safe_dump(cfg))
    proc = _snakemake(tmp_path, config)
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = tmp_path / "results" / "tiny_market"
    for stage in ("integrate", "floorplan"):
        m = read_json(run / "metrics" / f"{stage}.json")
        assert m["status"] == "skipped" and "planning-only" in m["reason"]
    plan = read_json(run / "plan" / "plan.json")
    assert all(t["done"] for t in plan["tasks"])
    for r, books in plan["accounts"].items():  # the books hold what each robot drove
        assert books["cost"] == pytest.approx(plan["travelled"][r])
    report = tmp_path / "reports" / "tiny_market"
    html = (report / "index.html").read_text()
    assert "Skipped: the plan has no stereo stations" in html
    exported = read_json(run / "export" / "export.json")["formats"]
    assert exported["colmap"]["status"] == exported["tum"]["status"] == "failed"
    assert "planning-only" in exported["colmap"]["reason"]
    assert 'id="dense"' not in html and 'id="calibrate"' not in html
    # the tours before and after the renegotiation at the hidden room's door
    assert "Renegotiation 1" in html
    for src in re.findall(r'src="([^"]+)"', html):
        assert (report / src).is_file(), src


def test_an_exploring_mission_plans_each_round_from_the_last_rounds_map(tmp_path):
    """configs/tiny_explore.yaml: round 0 on the outline, then round 1's stations for the walls
    round 0's map missed, rendered once planned; the mission's plan is the last round's."""
    config = REPO / "configs" / "tiny_explore.yaml"
    proc = _snakemake(tmp_path, config, env={READ_LOG_ENV: str(tmp_path / ".reads")})
    assert proc.returncode == 0, proc.stderr[-3000:]
    _assert_reads_declared(tmp_path)  # the rounds' jobs too
    run = tmp_path / "results" / "tiny_explore"
    r0 = read_json(run / "rounds" / "0" / "plan" / "stations.json")["stations"]
    r1 = read_json(run / "rounds" / "1" / "plan" / "stations.json")["stations"]
    final = read_json(run / "plan" / "stations.json")["stations"]
    assert r1[: len(r0)] == r0 and final == r1
    new = [s["id"] for s in r1[len(r0) :]]
    assert new and all(i.startswith("e1s") for i in new)
    for s in final:  # every station rendered, from the plan of the round that planned it
        assert (tmp_path / "renders" / "tiny_explore" / s["id"] / "left.png").is_file()
    assert (run / "rounds" / "0" / "map" / "global.ply").is_file()
    assert not (run / "rounds" / "1" / "map").exists()  # the last round's map is the mission's
    explore = read_json(run / "metrics" / "explore.json")
    assert explore["num_rounds"] == 2 and explore["stop"] == "plan.explore.rounds: 2 rounds done"
    first, last = explore["rounds"]
    assert last["driven_m"] > first["driven_m"]
    assert last["wall_completeness_10cm"] > first["wall_completeness_10cm"] + 0.05
    assert read_json(run / "metrics" / "plan.json")["routes"]["collision_free"]
    html = (tmp_path / "reports" / "tiny_explore" / "index.html").read_text()
    assert 'id="explore"' in html and "assets/explore.png" in html
    assert _planned_jobs(tmp_path, config) == {}  # the rounds stand as they are


def test_the_evaluations_declare_the_gt_they_read(tiny_workflow):
    """evaluate_plan checks the driven routes against the world's occupancy grid and
    evaluate_integrate scores the map over the surface the views' GT depth shows, so both
    declare those files: undeclared, a study's evaluate_plan ran before its shared world
    was copied in and failed ("occupancy grid file not found").
    """
    rules = ("evaluate_plan", "evaluate_integrate")
    proc = _snakemake(tiny_workflow, TINY, extra=("--dry-run", "--forcerun", *rules))
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout + proc.stderr

    def declared(rule):
        job = out.split(f"rule {rule}:", 1)[1].split("\n\n", 1)[0]
        return job.split("input:", 1)[1].splitlines()[0].replace(",", " ").split()

    assert "results/tiny/world/occupancy.npz" in declared("evaluate_plan")
    for sid in STATIONS:
        for side in ("left", "right"):
            assert f"renders/tiny/{sid}/{side}_depth_gt.npy" in declared("evaluate_integrate")


def _declared_jobs(workdir: Path) -> dict[tuple, tuple[set, set]]:
    """Each ``colony`` command of a finished run: {its arguments: (declared inputs, outputs)}.

    From Snakemake's records (``.snakemake/metadata``: a file per output, its name the
    output's path in base64, split into folders where long, holding the job's ``input``
    and ``shellcmd``).
    """
    jobs: dict[tuple, tuple[set, set]] = {}
    meta = workdir / ".snakemake" / "metadata"
    for path in meta.rglob("*"):
        if not path.is_file():
            continue
        record = json.loads(path.read_text())
        parts = (q.lstrip("@") for q in path.relative_to(meta).parts)  # "@": a folder's chunk
        output = base64.urlsafe_b64decode("".join(parts)).decode()
        for command in re.split(r"&&|;", record.get("shellcmd") or ""):
            words = shlex.split(command.split(">", 1)[0])
            if words[:1] == ["colony"]:
                _, outputs = jobs.setdefault(tuple(words[1:]), (set(record["input"]), set()))
                outputs.update([output, *record.get("log", [])])
    return jobs


def _undeclared_reads(workdir: Path, log: dict, declared: tuple[set, set]) -> list[str]:
    """The run's files a ``colony`` process read (`pipeline.io.log_reads`) that its job
    neither declares as input nor writes. Allowed: its inputs and what lies under its input
    folders, its outputs and logs, and its own scratch folders (`pipeline.io.staged_outputs`
    writes ``X/name`` into ``X/.name.<8 random characters>`` first)."""
    inputs, outputs = declared
    allowed = inputs | outputs
    found = []
    for path in _run_files(workdir, log):
        parts = [re.sub(r"^\.(.+)\.[a-z0-9_]{8}$", r"\1", q) for q in Path(path).parts]
        rel = str(Path(*parts))
        if not any(rel == a or rel.startswith(a.rstrip("/") + "/") for a in allowed):
            found.append(rel)
    return found


def _run_files(workdir: Path, log: dict) -> list[str]:
    """The files of the run a logged process read, relative to the run's folder (not the
    code, the Python installation or the temp folder)."""
    rel = (os.path.relpath(p, workdir) for p in log["read"])
    return [r for r in rel if r.split(os.sep, 1)[0] in ("results", "renders", "reports")]


def _read_logs(workdir: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted((workdir / ".reads").glob("*.json"))]


def _assert_reads_declared(workdir: Path) -> None:
    """Every ``colony`` job of a finished run left a log, every ``colony`` process was one
    of its jobs, and each read only what its job declares (`_undeclared_reads`)."""
    jobs = _declared_jobs(workdir)
    logs = _read_logs(workdir)
    assert len(jobs) >= 10
    assert set(jobs) <= {tuple(log["argv"][1:]) for log in logs}  # each job ran and logged
    undeclared, unknown = {}, []
    for log in logs:
        argv = tuple(log["argv"][1:])
        if argv not in jobs:
            unknown.append(argv)
            continue
        assert _run_files(workdir, log), argv  # it read its config at least: the log sees it
        found = _undeclared_reads(workdir, log, jobs[argv])
        if found:
            undeclared[" ".join(argv)] = found
    assert not unknown, unknown[:3]
    assert undeclared == {}, undeclared


def test_every_job_reads_only_what_it_declares(tiny_workflow):
    """Every ``colony`` job of the tiny mission read only its declared inputs and its own
    outputs: Snakemake runs a job once its inputs exist, a study copies a job whose inputs
    agree with another variant's, and a cluster's node holds only what the job declares,
    so an undeclared read works here by luck (another job wrote the file first) and
    fails there. The storage-plugin rerun misses a read of a file another job declares;
    this sees every read (Python's audit hook, and the C++ readers' `declare_read`)."""
    # the log sees Python's reads and the C++ readers' (OpenCV, Open3D, Mitsuba)
    logs = _read_logs(tiny_workflow)
    read = {os.path.relpath(p, tiny_workflow) for log in logs for p in log["read"]}
    for name in ("pairs/s00/calib.json", "pairs/s00/dense.ply", "world/parts/floor_corridor.ply"):
        assert f"results/tiny/{name}" in read, name
    assert "renders/tiny/s00/left.png" in read
    _assert_reads_declared(tiny_workflow)


def test_the_workflow_lints_clean():
    """`snakemake --lint` finds nothing but the missing conda/container directives (the
    workflow installs into one venv, `make setup`)."""
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "--lint", "--configfile", str(TINY)],
        cwd=REPO,
        capture_output=True,
        text=True,
        env=ENV,
    )
    kinds = set(re.findall(r"^    \* (.+?):$", proc.stdout + proc.stderr, re.M))
    assert kinds <= {"Specify a conda environment or container for each rule."}, kinds


def test_the_exports_read_back_in_colmap_tum_and_geojson(tiny_workflow):
    """results/<run>/export/: the COLMAP model read back with pycolmap holds every view at its
    optimised pose and the sparse points where their pixels see them; the TUM trajectories
    are the poses; the GeoJSON is the floor plan."""
    import pycolmap
    from scipy.spatial.transform import Rotation
    from shapely.geometry import shape

    run = tiny_workflow / "results" / "tiny"
    export = run / "export"
    record = read_json(export / "export.json")["formats"]
    assert {f: r["status"] for f, r in record.items()} == dict.fromkeys(
        ("colmap", "tum", "geojson"), "ok"
    )
    views = {k: np.array(v) for k, v in read_json(run / "map" / "poses.json")["views"].items()}
    model = pycolmap.Reconstruction(str(export / "colmap" / "sparse" / "0"))
    assert sorted(im.name for im in model.images.values()) == sorted(f"{v}.png" for v in views)
    points = 0
    for image in model.images.values():
        view = image.name.removesuffix(".png")
        assert np.allclose(image.projection_center(), views[view][:3, 3], atol=1e-9)
        assert (export / "colmap" / "images" / image.name).read_bytes() == (
            tiny_workflow / "renders" / "tiny" / image.name
        ).read_bytes()
        cams = read_json(tiny_workflow / "renders" / "tiny" / view.split("/")[0] / "cameras.json")
        K = np.array(cams[view.split("/")[1]]["K"])
        # COLMAP's pixel centres at +0.5: its principal point is colony's + 0.5
        assert np.allclose(image.camera.params, [K[0, 0], K[1, 1], K[0, 2] + 0.5, K[1, 2] + 0.5])
        points += image.num_points3D
    sparse = [read_json(p) for p in sorted(run.glob("pairs/*/sparse.json"))]
    in_map = [s for s in sparse if s["status"] == "ok" and f"{s['station']}/left" in views]
    assert model.num_points3D() == sum(s["num_points"] for s in in_map) > 0
    assert points == 2 * model.num_points3D()
    # the points project onto their own keypoints at the optimised poses
    assert model.compute_mean_reprojection_error() < 1.0
    # TUM: a robot's optimised trajectory is its views' poses, in capture order
    robots = {
        read_json(p)[side]["robot"]
        for p in (tiny_workflow / "renders" / "tiny").glob("*/cameras.json")
        for side in ("left", "right")
    }
    assert record["tum"]["robots"] == sorted(robots)
    for path in sorted((export / "tum").glob("*_optimised.txt")):
        rows = np.loadtxt(path, comments="#", ndmin=2)
        assert len(rows) and np.all(np.diff(rows[:, 0]) > 0)
        centres = {tuple(np.round(T[:3, 3], 6)): T for T in views.values()}
        for row in rows:
            T = centres[tuple(np.round(row[1:4], 6))]
            assert np.allclose(Rotation.from_quat(row[4:]).as_matrix(), T[:3, :3], atol=1e-6)
    plan = read_json(run / "floorplan" / "floorplan.json")
    collection = read_json(export / "floorplan.geojson")
    kinds = [f["properties"]["kind"] for f in collection["features"]]
    assert kinds.count("wall") == len(plan["walls"]) and kinds.count("room") == len(plan["rooms"])
    for feature in collection["features"]:
        if feature["properties"]["kind"] == "room":
            room = next(r for r in plan["rooms"] if r["id"] == feature["properties"]["id"])
            x, y = np.array(room["polygon"]).T  # the shoelace formula
            area = 0.5 * abs(x @ np.roll(y, -1) - y @ np.roll(x, -1))
            assert shape(feature["geometry"]).area == pytest.approx(area)
            assert feature["properties"]["area_m2"] == pytest.approx(area)


def test_a_distance_between_two_pixels_is_measured_with_its_std(tiny_workflow):
    """`colony measure --view S/left --pixels`: the distance between two pixels' points,
    against the GT points at the same pixels, within its stated std; bad views and pixels
    are clear errors."""
    import json

    run = tiny_workflow / "results" / "tiny"
    sid = next(s for s in STATIONS if read_json(run / "pairs" / s / "dense.json")["status"] == "ok")
    depth = np.load(run / "pairs" / sid / "depth.npy")
    gt = np.load(tiny_workflow / "renders" / "tiny" / sid / "left_depth_gt.npy")
    from pipeline.io import read_image

    stereo = read_image(run / "pairs" / sid / "mask.png")[..., 0] == 255
    v, u = np.nonzero((depth > 0) & (gt > 0) & stereo)
    a, b = np.argmin(u), np.argmax(u)  # far apart: the left- and rightmost pixels

    def measure(*args):
        config = run / "config" / "measure.yaml"
        cmd = ["colony", "measure", "--config", str(config), *args]
        return subprocess.run(cmd, cwd=tiny_workflow, env=ENV, capture_output=True, text=True)

    proc = measure("--view", f"{sid}/left", "--pixels", f"{u[a]},{v[a]}", f"{u[b]},{v[b]}")
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout)
    K = np.array(read_json(tiny_workflow / "renders" / "tiny" / sid / "cameras.json")["left"]["K"])
    rays = np.linalg.solve(K, np.array([[u[a], u[b]], [v[a], v[b]], [1.0, 1.0]])).T
    truth = np.linalg.norm(rays[0] * gt[v[a], u[a]] - rays[1] * gt[v[b], u[b]])
    assert out["sources"] == ["stereo", "stereo"] and out["pair_scale"] > 0
    assert out["sigma_m"] > 0 and abs(out["distance_m"] - truth) < 3 * out["sigma_m"] + 0.01
    assert len(out["points_world"]) == 2
    # the right view has no depth map; a pixel without depth is refused
    proc = measure("--view", f"{sid}/right", "--pixels", "1,1", "2,2")
    assert proc.returncode == 2 and f"give {sid}/left" in proc.stderr
    hole = np.argwhere(depth == 0)
    if len(hole):
        y, x = hole[0]
        proc = measure("--view", f"{sid}/left", "--pixels", f"{x},{y}", f"{u[a]},{v[a]}")
        assert proc.returncode == 2 and "has no depth at" in proc.stderr
    proc = measure("--points", "1,2", "3,4,5")
    assert proc.returncode == 2 and "--points" in proc.stderr
    # two points of the map: their distance, with the map's noise there
    from pipeline.io import read_ply_points

    cloud, _ = read_ply_points(run / "map" / "global.ply")
    p, q = cloud[0], cloud[-1]
    proc = measure("--points", ",".join(map(str, p)), ",".join(map(str, q)))
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout)
    assert out["distance_m"] == pytest.approx(np.linalg.norm(p - q), abs=1e-9)
    assert 0 <= out["sigma_m"] < 0.05
    proc = measure("--points", "1000,0,0", ",".join(map(str, q)))
    assert proc.returncode == 2 and "no map point within" in proc.stderr


def test_a_query_reconstructs_a_region_at_full_detail_beside_the_map(tiny_workflow):
    """`colony query --region`: the stations that see a room, its cloud at 5 mm, and its
    scores beside the global map's on the same GT reference; bad regions are errors."""
    run = tiny_workflow / "results" / "tiny"
    room = read_json(run / "world" / "floorplan_gt.json")["rooms"][0]["polygon"]

    def query(*args):
        config = run / "config" / "effective.yaml"
        cmd = ["colony", "query", "--config", str(config), *args]
        return subprocess.run(cmd, cwd=tiny_workflow, env=ENV, capture_output=True, text=True)

    proc = query("--region", *(f"{x},{y}" for x, y in room), "--name", "room0")
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = run / "query" / "room0"
    record = read_json(out / "query.json")
    in_map = read_json(run / "map" / "integrate.json")["stations_in_map"]
    assert record["stations"] and set(record["stations"]) <= set(in_map)
    from pipeline.io import read_ply_points

    cloud, _ = read_ply_points(out / "cloud.ply")
    assert len(cloud) == record["num_points"] > 0
    from matplotlib.path import Path as Polygon

    assert Polygon(np.array(room)).contains_points(cloud[:, :2]).all()
    metrics = read_json(out / "metrics.json")
    q, g = metrics["query"], metrics["global_map"]
    assert q["num_reference_points"] == g["num_reference_points"] > 0
    assert q["num_map_points"] > g["num_map_points"]  # finer than the map's voxel
    # at 1 cm the full detail finds more of the surface
    assert q["tolerances"][0]["completeness"] > g["tolerances"][0]["completeness"]
    assert "| 1 cm |" in (out / "report.md").read_text()
    for bad, message in (
        (("1,2,3",), "expected X0,Y0,X1,Y1"),
        (("1,1,1,5",), "no area"),
        (("100,100,101,101",), "no station of the map sees"),
    ):
        proc = query("--region", *bad)
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr[-500:]
