"""The ``colony`` command: one subcommand per pipeline stage.

Thin on purpose: parse, load the validated config, call the stage's ``run``,
and turn bad input into a one-line message and a non-zero exit code.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Callable
from pathlib import Path

from pipeline import config as config_mod
from pipeline.io import READ_LOG_ENV, InputError, log_reads

log = logging.getLogger("pipeline")

EXIT_BAD_INPUT = 2


def _world(args, cfg):
    from pipeline import world

    world.run(cfg)


def _plan(args, cfg):
    from pipeline import plan

    if args.round is not None and args.round < 0:
        raise InputError(f"--round: expected 0 or more, got {args.round}")
    if args.previous is not None and args.round in (None, 0):
        raise InputError("--previous: the last round's folder, for --round 1 and later")
    plan.run(cfg, args.round, None if args.previous is None else Path(args.previous))


def _render(args, cfg):
    from pipeline import render

    if args.threads is not None and args.threads < 1:
        raise InputError(f"--threads: expected a positive number, got {args.threads}")
    if (args.station is None) == (args.viewpoints is None):
        raise InputError("give --station ID, or --viewpoints DIR (colony view --choose's)")
    if args.viewpoints is not None:
        from pipeline.render.stage import render_views

        render_views(cfg, Path(args.viewpoints), args.threads)
        return
    render.run(cfg, args.station, args.threads)


def _calibrate(args, cfg):
    from pipeline import calibrate

    calibrate.run(cfg, args.station)


def _compare(args, cfg):
    if args.stage == "calibrate":
        from pipeline.calibrate import compare
    else:
        from pipeline.dense import compare
    compare.run(cfg, args.station)


def _sparse(args, cfg):
    from pipeline import sparse

    sparse.run(cfg, args.station)


def _dense(args, cfg):
    from pipeline import dense

    standalone = (args.left, args.right, args.min_disparity, args.num_disparities, args.out)
    if args.station is not None:
        if cfg is None:
            raise config_mod.ConfigError("--station needs --config")
        if any(v is not None for v in standalone):
            raise InputError("give either --config with --station, or the stand-alone options")
        dense.run(cfg, args.station)
        return
    if any(v is None for v in standalone):
        raise InputError(
            "stand-alone stereo needs --left, --right, --min-disparity, --num-disparities and "
            "--out (or give --config and --station)"
        )
    if cfg is not None:
        params = cfg.dense
    else:
        params = config_mod.from_dict({"run": "standalone", "dense": dense.STANDALONE}).dense
    dense.run_standalone(*standalone, params)


def _integrate(args, cfg):
    from pipeline import integrate

    standalone = (args.g2o, args.out)
    if cfg is not None and not any(standalone):
        integrate.run(cfg)
        return
    if cfg is None and all(standalone):
        params = config_mod.from_dict({"run": "standalone"}).integrate
        integrate.run_standalone(args.g2o, args.out, params)
        return
    raise InputError("give either --config, or --g2o IN.g2o with --out OUT.g2o")


def _floorplan(args, cfg):
    from pipeline import floorplan

    floorplan.run(cfg)


def _export(args, cfg):
    from pipeline import export

    export.run(cfg, tuple(args.format))


def _comma_numbers(values: list[str], what: str) -> list[list[float]]:
    """Each ``A,B,...`` string of an option as its numbers (finite)."""
    import math

    try:
        nums = [[float(x) for x in v.split(",")] for v in values]
    except ValueError as exc:
        raise InputError(f"{what}: expected numbers, got {values}") from exc
    if not all(math.isfinite(x) for n in nums for x in n):
        raise InputError(f"{what}: expected finite numbers, got {values}")
    return nums


def _coordinates(values: list[str], n: int, what: str):
    """``U,V`` or ``X,Y,Z`` strings as a (2, n) array."""
    import numpy as np

    nums = _comma_numbers(values, what)
    if len(nums) != 2 or any(len(x) != n for x in nums):
        raise InputError(f"{what}: expected two points of {n} numbers, got {values}")
    return np.array(nums, dtype=float)


def _view(args, cfg):
    from pipeline import view

    if args.choose:
        view.choose(cfg)
    else:
        view.run(cfg)


def _measure(args, cfg):
    import json

    from pipeline import measure
    from pipeline.io import _to_plain

    if args.points is not None and (args.view or args.pixels):
        raise InputError("give either --view with --pixels, or --points")
    if args.points is not None:
        result = measure.measure_points(cfg, _coordinates(args.points, 3, "--points"))
    elif args.view or args.pixels:
        if not (args.view and args.pixels):
            raise InputError("--view and --pixels go together")
        result = measure.measure_pixels(cfg, args.view, _coordinates(args.pixels, 2, "--pixels"))
    else:
        measure.run(cfg)
        return
    print(json.dumps(_to_plain(result), indent=1))


def _region(values: list[str]):
    """``X0,Y0,X1,Y1`` (a rectangle) or three or more ``X,Y`` corners, as a polygon (M, 2)."""
    import numpy as np

    nums = _comma_numbers(values, "--region")
    if len(nums) == 1 and len(nums[0]) == 4:
        x0, y0, x1, y1 = nums[0]
        if x0 == x1 or y0 == y1:
            raise InputError(f"--region: the rectangle {values[0]} has no area")
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    if len(nums) >= 3 and all(len(n) == 2 for n in nums):
        return np.array(nums)
    raise InputError(f"--region: expected X0,Y0,X1,Y1 or three or more X,Y corners, got {values}")


def _query(args, cfg):
    from pipeline import query
    from pipeline.evaluate.query import query_metrics, report_markdown
    from pipeline.io import read_json, read_ply_points, write_json

    if not args.name or "/" in args.name or args.name.startswith("."):
        raise InputError(f"--name: expected a plain folder name, got {args.name!r}")
    polygon = _region(args.region)

    def score(folder):  # against GT, beside the map's points there (evaluation code)
        cloud, _ = read_ply_points(folder / "cloud.ply", colours=False)
        metrics = query_metrics(cfg, polygon, cloud)
        write_json(folder / "metrics.json", metrics)
        text = report_markdown(args.name, read_json(folder / "query.json"), metrics)
        (folder / "report.md").write_text(text)

    scored = (cfg.world_dir / "mesh.ply").is_file()
    if not scored:
        log.warning("query: no ground truth in %s: the region is not scored", cfg.world_dir)
    out = query.run(cfg, polygon, args.name, args.voxel, score if scored else None)
    log.info("query: %s", out)


def _study(args, cfg):
    from pipeline import study

    if args.record:
        study.write_report(Path(args.record))
        return 0
    if not args.config:
        raise InputError("give --config STUDY.yaml (or --record, the workflow's own step)")
    if args.cores < 1:
        raise InputError(f"--cores: expected a positive number, got {args.cores}")
    study.load_file(args.config)  # a bad study stops here, before Snakemake starts
    try:
        study.run_workflow(Path(args.config), args.cores, "colony study", capture=False)
    except RuntimeError as exc:
        print(exc, file=sys.stderr)
        return 1
    return 0


def _worlds(args, cfg):
    from pipeline import worlds

    if args.cores < 1:
        raise InputError(f"--cores: expected a positive number, got {args.cores}")
    failed = worlds.run(Path(args.configs), args.cores, args.table_only)
    if failed:
        print(
            f"colony worlds: {len(failed)} missions failed ({', '.join(failed)}); "
            "they are counted in the table",
            file=sys.stderr,
        )
        return 1
    return 0


def _evaluate(args, cfg):
    from pipeline import evaluate

    evaluate.run(cfg, args.stage)


def _report(args, cfg):
    from pipeline import report

    report.run(cfg, args.effective)


def _auction(args, cfg):
    from pipeline.plan import auction

    auction.run(args.instance, args.out)


STAGES: dict[str, tuple[str, Callable]] = {
    "world": ("generate the procedural building and its ground truth", _world),
    "plan": ("place the stereo stations and the robots' prior poses", _plan),
    "render": ("render one station's stereo pair and GT depth with Mitsuba", _render),
    "calibrate": ("recover one station's relative pose from prior-gated features", _calibrate),
    "compare": (
        "the comparison methods of one station: calibrations (evaluate.calibration_methods) "
        "or OpenCV SGBM defaults",
        _compare,
    ),
    "sparse": ("triangulate one calibrated station's inlier matches", _sparse),
    "dense": ("dense stereo of one station, or of any rectified pair (stand-alone)", _dense),
    "integrate": ("pose-graph integration of the pair maps, or of any g2o file", _integrate),
    "floorplan": ("cut walls, doors and rooms from the integrated map", _floorplan),
    "measure": (
        "find and measure the objects in the map, or measure a distance between two pixels "
        "or points",
        _measure,
    ),
    "view": ("render the map from viewpoints no robot stood at", _view),
    "query": (
        "reconstruct a floor-plan region at full detail from every station that sees it, "
        "scored beside the global map",
        _query,
    ),
    "export": (
        "write the run's map as a COLMAP model, TUM trajectories and a GeoJSON floor plan",
        _export,
    ),
    "evaluate": ("score a stage's outputs against ground truth", _evaluate),
    "report": ("write the HTML report from the metrics files", _report),
    "auction": ("run the market alone on an instance file (docs/DESIGN.md)", _auction),
    "study": (
        "run a study's variants in one workflow (shared jobs run once) and compare them",
        _study,
    ),
    "worlds": ("run every evaluation mission of a folder and tabulate their scores", _worlds),
}

#: What each stage reads and writes (R = results/<run>, renders/<run> = the run's renders).
FILES = {
    "world": (
        "nothing",
        "R/world/: world.json, mesh.ply, floorplan_gt.json, occupancy.npz, "
        "preview.png, parts/, textures/",
    ),
    "plan": (
        "R/world/world.json, occupancy.npz (world)",
        "R/plan/: stations.json, plan.json; GT: stations_gt.json",
    ),
    "render": (
        "R/world/ (world), R/plan/stations.json, stations_gt.json (plan); --viewpoints: "
        "R/viewpoints/viewpoints.json (view --choose)",
        "renders/<run>/<station>/: left.png, right.png, cameras.json; GT: cameras_gt.json, "
        "left_depth_gt.npy, right_depth_gt.npy; --viewpoints: renders/<run>/views/<id>/gt.png, "
        "depth_gt.npy",
    ),
    "calibrate": (
        "renders/<run>/<station>/: left.png, right.png, cameras.json (render)",
        "R/pairs/<station>/: calib.json, matches.npz, features.png, gating.png",
    ),
    "compare": (
        "renders/<run>/<station>/ (render); R/pairs/<station>/calib.json, matches.npz "
        "(calibrate); --stage dense: dense.json (dense)",
        "R/pairs/<station>/: compare.json, compare.npz; --stage dense: compare_dense.json, "
        "compare_dense.npz",
    ),
    "sparse": (
        "R/pairs/<station>/calib.json, matches.npz (calibrate), the station's render",
        "R/pairs/<station>/: sparse.npz, sparse.ply, sparse.json, sparse_depth.png",
    ),
    "dense": (
        "R/pairs/<station>/calib.json, sparse.json (calibrate, sparse), the render; "
        "stand-alone: a rectified pair",
        "R/pairs/<station>/: depth.npy, mask.png, dense.ply, dense.json, "
        "dense_preview.png; stand-alone: --out/disparity.npy",
    ),
    "integrate": (
        "R/plan/ (plan), R/pairs/*/ (calibrate, dense), the renders; stand-alone: a g2o file",
        "R/map/: posegraph.g2o, poses.json, global.ply, integrate.json",
    ),
    "floorplan": (
        "R/map/global.ply, integrate.json (integrate)",
        "R/floorplan/: floorplan.json, floorplan.svg, occupancy.npz, occupancy.png, "
        "traversable.npz, traversable.png",
    ),
    "measure": (
        "R/map/global.ply (integrate), R/floorplan/floorplan.json (floorplan); --view: "
        "R/pairs/<station>/depth.npy, dense.json, calib.json, the render's cameras.json, "
        "R/map/poses.json",
        "R/measure/objects.json; --view, --points: the measurement as JSON on stdout",
    ),
    "view": (
        "R/viewpoints/viewpoints.json (--choose: R/plan/stations.json, R/world/world.json), "
        "R/map/poses.json, integrate.json (integrate), R/pairs/*/dense.ply, depth.npy "
        "(dense), the renders' left.png, cameras.json",
        "R/views/: views.json, <id>/render.png, <id>/depth.npy; --choose: "
        "R/viewpoints/viewpoints.json",
    ),
    "query": (
        "R/map/poses.json, integrate.json, global.ply (integrate), R/pairs/*/dense.ply "
        "(dense); for the score, R/world/mesh.ply and the GT depth maps",
        "R/query/<name>/: cloud.ply, query.json; metrics.json, report.md",
    ),
    "export": (
        "R/map/poses.json, integrate.json (integrate), R/pairs/*/sparse.npz, sparse.ply, "
        "sparse.json (sparse), the renders, R/plan/plan.json, stations.json (plan), "
        "R/floorplan/floorplan.json (floorplan)",
        "R/export/: colmap/ (images/, sparse/0/*.bin), tum/<robot>_optimised.txt, "
        "<robot>_odometry.txt, floorplan.geojson, export.json",
    ),
    "evaluate": (
        "the stage's outputs and the ground truth (world, GT poses and depth); floorplan: "
        "also plan/plan.json and map/poses.json (routes between captures)",
        "R/metrics/<stage>.json (summary: the scorecard against targets:, casualties, runtimes)",
    ),
    "report": (
        "R/metrics/*.json (evaluate, summary included), the figures they name",
        "reports/<run>/index.html",
    ),
    "auction": ("an instance JSON", "a result JSON"),
    "study": (
        "a study file (configs/studies/)",
        "one run per variant; results/<study>/: variants.json, metrics/study.json; "
        "reports/<study>/index.html",
    ),
    "worlds": (
        "a folder of run configs (default configs/worlds/)",
        "one run per config; results/worlds/: table.json, table.md; reports/worlds/index.html",
    ),
}
_LAYOUT = config_mod.layout("<run>")

#: The artifact folders each stage reads or writes (``--world DIR`` ..., `Config.folder`).
STAGE_FOLDERS = {
    "world": ("world",),
    "plan": ("world", "plan"),
    "render": ("world", "plan", "renders"),
    "calibrate": ("renders", "pairs"),
    "compare": ("renders", "pairs"),
    "sparse": ("renders", "pairs"),
    "dense": ("renders", "pairs"),
    "integrate": ("plan", "renders", "pairs", "map"),
    "floorplan": ("map", "floorplan"),
    "export": ("plan", "renders", "pairs", "map", "floorplan", "export"),
    "measure": ("renders", "pairs", "map", "floorplan", "measure"),
    "query": ("world", "plan", "renders", "pairs", "map", "query"),
    "view": ("world", "plan", "renders", "pairs", "map", "viewpoints", "views"),
    "evaluate": tuple(k for k in config_mod.FOLDERS if k not in ("export", "query", "report")),
    "report": ("world", "renders", "pairs", "map", "floorplan", "metrics", "report"),
}

NEEDS_CONFIG = {
    name for name in STAGES if name not in ("auction", "dense", "integrate", "worlds", "study")
}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``colony``."""
    parser = argparse.ArgumentParser(
        prog="colony",
        description="colony: multi-robot cooperative-stereo mapping, one subcommand per stage.",
        epilog="Each stage's help names its inputs and outputs. The workflow (Snakefile) runs "
        "them all in order; see README.md.",
    )
    parser.add_argument("--version", action="version", version=f"colony {_version()}")
    verbose = argparse.ArgumentParser(add_help=False)
    verbose.add_argument(
        "-v", "--verbose", action="store_true", default=argparse.SUPPRESS, help="debug logging"
    )
    verbose.add_argument(
        "--workdir",
        metavar="DIR",
        default=argparse.SUPPRESS,
        help="where results/, renders/ and reports/ are (default: the current directory)",
    )
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    parser.add_argument("--workdir", metavar="DIR", default=".", help=argparse.SUPPRESS)
    sub = parser.add_subparsers(dest="command", required=True, metavar="STAGE")
    for name, (help_text, _) in STAGES.items():
        reads, writes = FILES[name]
        p = sub.add_parser(
            name,
            help=help_text,
            description=f"{help_text}.\n\nreads:  {reads}\nwrites: {writes}",
            formatter_class=argparse.RawDescriptionHelpFormatter,
            parents=[verbose],
        )
        if name in NEEDS_CONFIG:
            p.add_argument("--config", required=True, metavar="FILE", help="run config (YAML)")
        for kind in STAGE_FOLDERS.get(name, ()):
            p.add_argument(
                f"--{kind}",
                metavar="DIR",
                dest=f"folder_{kind}",
                help=f"the {kind} folder (default: the run's, {_LAYOUT[kind]}; relative to "
                "--workdir)",
            )
        if name == "plan":
            p.add_argument(
                "--round",
                type=int,
                metavar="K",
                help="an exploration round (plan.explore): every station so far, and "
                "mission.npz, where the next round sets off",
            )
            p.add_argument(
                "--previous",
                metavar="DIR",
                help="--round 1 and later: the last round's folder, with its plan/, map/ "
                "(integrate) and floorplan/ (relative to --workdir)",
            )
        if name == "dense":
            p.add_argument("--config", metavar="FILE", help="run config (YAML)")
            p.add_argument("--station", metavar="ID", help="station id (with --config)")
            p.add_argument("--left", metavar="L.png", help="stand-alone: rectified left image")
            p.add_argument("--right", metavar="R.png", help="stand-alone: rectified right image")
            p.add_argument("--min-disparity", type=int, metavar="A", help="stand-alone: px")
            p.add_argument(
                "--num-disparities", type=int, metavar="N", help="stand-alone: multiple of 16"
            )
            p.add_argument("--out", metavar="DIR", help="stand-alone: output folder")
        if name == "integrate":
            p.add_argument("--config", metavar="FILE", help="run config (YAML)")
            p.add_argument("--g2o", metavar="IN.g2o", help="stand-alone: pose graph to optimise")
            p.add_argument("--out", metavar="OUT.g2o", help="stand-alone: optimised graph")
        if name == "study":
            p.add_argument("--config", metavar="FILE", help="the study file (YAML)")
            p.add_argument("--cores", type=int, default=2, help="Snakemake cores")
            p.add_argument(
                "--record",
                metavar="FILE",
                help="write the study's page from results/<study>/variants.json and the "
                "variants' metrics (the workflow's last step), running nothing",
            )
        if name == "worlds":
            p.add_argument(
                "--configs",
                default="configs/worlds",
                metavar="DIR",
                help="the missions' configs (default: configs/worlds)",
            )
            p.add_argument("--cores", type=int, default=2, help="Snakemake cores per mission")
            p.add_argument(
                "--table-only",
                action="store_true",
                help="tabulate finished missions without running them",
            )
        if name == "export":
            from pipeline.export import FORMATS

            p.add_argument(
                "--format",
                nargs="+",
                choices=FORMATS,
                default=list(FORMATS),
                help="what to write (default: all); the export folder holds only these",
            )
        if name == "measure":
            p.add_argument("--view", metavar="S/left", help="a left view with a depth map")
            p.add_argument("--pixels", nargs=2, metavar="U,V", help="two pixels of --view")
            p.add_argument("--points", nargs=2, metavar="X,Y,Z", help="two world points, m")
        if name == "view":
            p.add_argument(
                "--choose",
                action="store_true",
                help="only choose the viewpoints (view.viewpoints) and write them",
            )
        if name == "query":
            p.add_argument(
                "--region",
                nargs="+",
                required=True,
                metavar="X,Y",
                help="X0,Y0,X1,Y1 (a rectangle) or three or more X,Y corners, world metres",
            )
            p.add_argument("--name", default="region", help="the query's folder name")
            p.add_argument(
                "--voxel", type=float, default=0.005, help="the cloud's voxel, m (0.005)"
            )
        if name == "report":
            p.add_argument(
                "--effective",
                metavar="FILE",
                help="the run's whole config to show (default: --config)",
            )
        if name == "auction":
            p.add_argument("--instance", required=True, metavar="IN", help="instance JSON")
            p.add_argument("--out", required=True, metavar="OUT", help="result JSON")
        if name in ("render", "calibrate", "compare", "sparse"):
            p.add_argument(
                "--station",
                required=name != "render",
                metavar="ID",
                help="station id from stations.json",
            )
        if name == "render":
            p.add_argument(
                "--viewpoints",
                metavar="DIR",
                help="render the GT scene at the viewpoints of DIR/viewpoints.json (colony view "
                "--choose) into renders/<run>/views/, instead of a station",
            )
            p.add_argument(
                "--threads",
                type=int,
                metavar="N",
                help="renderer threads (default: one per core); the pixels do not depend on it",
            )
        if name == "compare":
            p.add_argument(
                "--stage",
                required=True,
                choices=("calibrate", "dense"),
                help="calibrate: evaluate.calibration_methods; dense: OpenCV SGBM defaults",
            )
        if name == "evaluate":
            from pipeline.evaluate import STAGES as EVAL_STAGES

            p.add_argument(
                "--stage", required=True, choices=EVAL_STAGES, help="which stage to score"
            )
    return parser


def _enter(args) -> None:
    """Make paths of the command line absolute, then work in ``--workdir``."""
    workdir = Path(args.workdir)
    if not workdir.is_dir():
        raise InputError(f"--workdir: {workdir}: no such directory")
    for name in (
        "config",
        "left",
        "right",
        "out",
        "g2o",
        "instance",
        "effective",
        "configs",
        "record",
        "viewpoints",
    ):
        value = getattr(args, name, None)
        if value is not None:
            setattr(args, name, str(Path(value).resolve()))
    os.chdir(workdir)
    log.info("colony %s: working in %s", args.command, Path.cwd())


def _job_threads() -> None:
    """Keep OpenCV to the job's threads: Snakemake gives them in ``OMP_NUM_THREADS``.

    The numeric libraries read that variable; OpenCV's own thread pool does not, and took
    every core in each job, so two one-thread jobs at once each ran two threads (two SIFT
    comparisons of a station side by side: 3.8-4.0 s against 2.9-3.4 s with one each).
    """
    threads = os.environ.get("OMP_NUM_THREADS", "")
    if threads.isdigit() and int(threads) > 0:
        import cv2

        cv2.setNumThreads(int(threads))


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("colony")
    except PackageNotFoundError:
        return "unknown (not installed)"


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``colony`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        datefmt="%H:%M:%S",
        stream=sys.stderr,
    )
    _job_threads()
    if os.environ.get(READ_LOG_ENV):
        log_reads(os.environ[READ_LOG_ENV])
    try:
        _enter(args)
        wants_config = args.command in NEEDS_CONFIG or (
            args.command != "study" and getattr(args, "config", None)
        )
        cfg = config_mod.load(args.config) if wants_config else None
        if cfg is not None:
            folders = {k: getattr(args, f"folder_{k}") for k in STAGE_FOLDERS.get(args.command, ())}
            cfg = cfg.with_folders(**folders)
        code = STAGES[args.command][1](args, cfg)
    except (config_mod.ConfigError, InputError) as exc:
        print(f"colony {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return code or 0


if __name__ == "__main__":
    sys.exit(main())
