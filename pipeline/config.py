"""Run configuration: schema validation of the YAML and typed, frozen stage configs.

``pipeline/config.schema.yaml`` (also at ``workflow/schemas/``) is the single source of
keys, types and defaults. The workflow validates the merged config of a run once, with
every check here, writes it to ``results/<run>/config/effective.yaml`` and gives each
stage a file with only the sections that stage reads (`STAGE_SECTIONS`), so that an edit
of one section reruns only the stages that read it. A stage's config names its sections;
reading any other section of it is an error, not a silent default.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
import types
import typing
from dataclasses import dataclass
from pathlib import Path

import jsonschema
import yaml

REPO_ROOT = Path(__file__).resolve().parent.parent
SCHEMA_PATH = Path(__file__).resolve().parent / "config.schema.yaml"
#: libyaml's parser where PyYAML was built with it (the same documents, ten times faster)
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

#: The sections of the run config each stage (and each stage's evaluation) reads.
STAGE_SECTIONS: dict[str, tuple[str, ...]] = {
    "world": ("world",),
    "plan": ("camera", "plan", "failures"),
    "render": ("render", "failures"),
    "calibrate": ("camera", "calibrate"),
    "compare_calibrate": ("camera", "calibrate", "evaluate"),
    "compare_dense": ("dense",),
    "sparse": ("sparse",),
    "dense": ("dense",),
    "integrate": ("camera", "plan", "integrate"),
    "floorplan": ("floorplan",),
    "export": (),
    "measure": ("measure",),
    "view": ("view",),
    "evaluate_world": (),
    "evaluate_plan": (),
    "evaluate_render": ("evaluate",),
    "evaluate_calibrate": (),
    "evaluate_sparse": ("sparse",),
    "evaluate_dense": (),
    "evaluate_integrate": ("integrate",),
    "evaluate_floorplan": (),
    "evaluate_measure": ("measure",),
    "evaluate_view": (),
    "evaluate_explore": (),
    "evaluate_summary": ("targets",),
    "report": (),
}


#: Keys that are gone, and where they went: a config that still has one is refused with this.
MOVED = {
    "sweep": "the failure sweep is a study now (configs/studies/failures.yaml, README "
    "'Studies'); take the section out",
    "dense.require_refined_pose": "it is calibrate.require_refined_pose now (calibration "
    "fails the pair, and dense makes no depth of a failed pair)",
}


class ConfigError(ValueError):
    """A configuration file is missing, unreadable or does not match the schema."""


# ---------------------------------------------------------------- typed sections


@dataclass(frozen=True)
class WorldConfig:
    """The procedural building."""

    seed: int  #: generator seed; the same seed gives byte-identical outputs
    num_rooms: int  #: rooms (in a hall: the partitioned areas)
    room_width: tuple[float, float]  #: range of room extent along the corridor, m
    room_depth: tuple[float, float]  #: range of room extent away from the corridor, m
    corridor_width: float  #: corridor width, m
    #: ranges each building draws its dimensions from, m (a number in the file: one value)
    wall_thickness: tuple[float, float]  #: wall thickness
    ceiling_height: tuple[float, float]  #: floor-to-ceiling height
    door_width: float  #: door opening width, m
    door_height: tuple[float, float]  #: door opening height
    furniture_per_room: tuple[int, int]  #: range of furniture pieces per room
    posters_per_room: tuple[int, int]  #: range of posters per room
    texture_size: int  #: texture side, px
    texture_extent: float  #: metres of surface one texture tile covers
    light_radiance: float  #: radiance of ceiling lights
    lights_per_room: int  #: ceiling lights per room
    occupancy_resolution: float  #: occupancy cell size, m
    robot_radius: float  #: obstacle inflation radius, m
    layout: str = "corridor"  #: "corridor" | "branched" | "hall" (pipeline.world.layout)
    clutter_per_room: tuple[int, int] = (0, 0)  #: range of free-standing boxes and debris per room
    floor_tilt_std_deg: float = 0.0  #: std of the ground's tilt under a robot, deg (0: flat)


@dataclass(frozen=True)
class MountErrorConfig:
    """How far each robot's camera is mounted off the nominal mount (seeded, per robot)."""

    height_std_m: float = 0.0  #: height error's standard deviation, m
    pitch_std_deg: float = 0.0  #: pitch error's, deg
    roll_std_deg: float = 0.0  #: roll about the optical axis, deg


@dataclass(frozen=True)
class CameraConfig:
    """The camera every robot carries."""

    width: int  #: image width, px
    height: int  #: image height, px
    hfov_deg: float  #: horizontal field of view, deg
    mount_height: float  #: optical centre above the floor, m
    mount_pitch_deg: float  #: pitch, deg, positive up
    mount_error: MountErrorConfig = MountErrorConfig()  #: the mounts as built (absent: exact)

    @property
    def hfov(self) -> float:
        """Horizontal field of view, radians."""
        return math.radians(self.hfov_deg)

    @property
    def pitch(self) -> float:
        """Mount pitch, radians."""
        return math.radians(self.mount_pitch_deg)


@dataclass(frozen=True)
class Viewpoint:
    """One robot's pose at a station (manual mode)."""

    robot: str  #: robot id
    x: float  #: world x, m
    y: float  #: world y, m
    yaw_deg: float  #: heading, deg

    @property
    def yaw(self) -> float:
        """Heading, radians."""
        return math.radians(self.yaw_deg)


@dataclass(frozen=True)
class StationConfig:
    """A manually placed stereo station."""

    id: str  #: station id
    left: Viewpoint  #: left (reference) viewpoint
    right: Viewpoint  #: right viewpoint


@dataclass(frozen=True)
class RobotConfig:
    """A robot of the team and its start pose."""

    id: str  #: robot id
    x: float | None = None  #: start x, m (None with y: a place at the entrance)
    y: float | None = None  #: start y, m
    yaw_deg: float = 0.0  #: start heading, deg


@dataclass(frozen=True)
class FailureConfig:
    """A robot that fails at a mission time."""

    robot: str  #: robot id
    time: float  #: mission time, s


@dataclass(frozen=True)
class ExploreConfig:
    """Exploration rounds: the map's gaps planned as new stations, round after round."""

    rounds: int  #: most capture rounds; 1: the mission's own stations alone
    min_gain: float  #: stop once a round adds less than this share of the walls seen
    budget_m: float | None  #: stop once the team has driven this far, m (None: no budget)


@dataclass(frozen=True)
class OdometryConfig:
    """Dead-reckoning noise."""

    trans_std: float  #: m per sqrt(m)
    yaw_std_per_m_deg: float  #: deg per sqrt(m)
    yaw_std_per_rad_deg: float  #: deg per sqrt(rad)


@dataclass(frozen=True)
class PlanConfig:
    """Where the robots observe from."""

    mode: str  #: "manual" | "auction"
    seed: int  #: seed of the prior-pose noise
    prior_xy_std: float  #: std of a robot's x and y belief, m
    prior_yaw_std_deg: float  #: std of a robot's heading belief, deg
    bound_sigma: float  #: prior bounds as this multiple of the relative error std
    stations: tuple[StationConfig, ...]  #: manual stations
    robots: tuple[RobotConfig, ...]  #: auction mode: the team
    generate_stations: bool  #: auction mode: generate stereo stations
    baseline: float  #: station baseline, m
    coverage: float  #: wall share the stations must see
    max_stations: int  #: cap on generated stations
    candidate_spacing: float  #: candidate lattice spacing, m
    headings: int  #: headings per candidate
    range: tuple[float, float]  #: wall distance band, m
    cities: int  #: known single-robot observation points
    hidden_rooms: tuple[str, ...]  #: rooms revealed at their doorway
    hidden_cities: int  #: observation points hidden in those rooms
    speed: float  #: robot speed, m/s
    dwell: float  #: time at a task, s
    deals: tuple[str, ...]  #: deal kinds allowed
    objective: str  #: distance | makespan | weighted
    makespan_weight: float  #: weighted: weight of the longest work
    odometry: OdometryConfig  #: dead-reckoning noise
    knowledge: str = "oracle"  #: oracle | outline | none: what the planner knows of the building
    outline_error_m: float = 0.1  #: outline: std of each wall line's position error, m
    explore: ExploreConfig = ExploreConfig(1, 0.02, None)  #: exploration rounds


@dataclass(frozen=True)
class RenderConfig:
    """The Mitsuba renderer."""

    variant: str  #: auto | llvm_ad_rgb | scalar_rgb
    spp: int  #: samples per pixel
    sampler: str  #: Mitsuba sample generator of the RGB pass
    max_depth: int  #: longest light path
    exposure: float  #: linear radiance scale before sRGB
    seed: int  #: sampler seed
    near_clip: float  #: sensor near clip, m
    denoiser: str = "none"  #: none | oidn (absent: none)


@dataclass(frozen=True)
class CalibrateConfig:
    """Cooperative calibration of a pair."""

    descriptor: str  #: "invariants" | "sift"
    fallback: str | None  #: descriptor tried where ``descriptor`` fails a pair; None: none
    num_features: int  #: interest points per image
    ratio: float  #: Lowe's ratio
    gated: bool  #: restrict candidates to the pose-prior region
    threshold_px: float  #: robust inlier threshold, px
    min_inliers: int  #: fewer inliers fail the pair
    bound_slack: float  #: an estimate beyond this times the bounds fails the pair
    min_floor_score: float  #: floor-sweep ZNCC needed to take the scale from the floor
    dense_refine: bool  #: refine the pose by the dense matches' vertical offsets
    dense_refine_iterations: int  #: most rounds of the dense refinement
    require_refined_pose: bool  #: fail pairs whose pose the dense refinement could not confirm
    refine_stereo: MatcherConfig  #: the dense refinement's matcher


@dataclass(frozen=True)
class SparseConfig:
    """Triangulation of the inliers."""

    max_reprojection_px: float  #: reprojection rejection threshold, px
    min_angle_deg: float  #: triangulation angle rejection threshold, deg
    disparity_sigma_px: float  #: matching noise for the depth uncertainty, px


@dataclass(frozen=True, kw_only=True)
class MatcherConfig:
    """A rectified pair's matcher: SGBM with its checks, and the rectification.

    The dense stage's (`DenseConfig` adds its passes) and the calibration's dense
    refinement's (``calibrate.refine_stereo``), each set on its own.
    """

    block_size: int  #: SGBM block side, px
    p1: int  #: SGBM small-change penalty (0 = auto)
    p2: int  #: SGBM large-change penalty (0 = auto)
    mode: str  #: sgbm | hh | sgbm_3way | hh4
    uniqueness_ratio: int  #: percent
    speckle_window: int  #: px, 0 = off
    speckle_range: int  #: px
    lr_max_diff: float | None  #: left-right check tolerance, px (None: no check)
    edge_jump_px: float  #: disparity step that marks a depth edge, px (0 = keep edges)
    min_zncc: float  #: least ZNCC of a match's windows (-1 = off)
    hole_rim_px: tuple[int, int]  #: rim dropped around holes, (along, across) the rows, px
    hole_min_area: int  #: smaller holes keep their rim, px
    wls: bool  #: WLS filtering
    wls_lambda: float  #: WLS smoothness
    wls_sigma: float  #: WLS colour sensitivity
    disparity_margin: float  #: range widening share
    max_num_disparities: int  #: wider ranges fail the pair
    max_epipole_margin: float  #: epipole exclusion zone, share of image size
    max_rectify_rotation_deg: float  #: largest rectifying rotation, deg
    rectify_alpha: float | str  #: OpenCV's free scaling, or "auto" (rectify.ALPHAS' best)
    interpolation: str  #: remap of the rectified images: nearest | linear | cubic | lanczos4


@dataclass(frozen=True, kw_only=True)
class DenseConfig(MatcherConfig):
    """Dense stereo of a calibrated pair: the matcher, its extra passes, the floor and planes."""

    fill: str  #: none | background: what becomes of rejected pixels
    stretch: tuple[float, ...]  #: factors of the extra passes with the right image stretched
    wide_block_size: int  #: block side of an extra pass for weak texture (0 = off)
    floor_plane: bool  #: fill the floor by testing its known plane
    floor_min_zncc: float  #: floor test threshold
    plane_sweep: bool  #: sweep wall and ceiling planes over what is still empty
    plane_min_zncc: float  #: plane sweep threshold


@dataclass(frozen=True)
class IntegrateConfig:
    """Pose-graph integration of the pair maps."""

    robust: str  #: gnc | huber | none
    huber_k: float  #: Huber threshold, std
    gnc_inlier_probability: float  #: GNC chi-square inlier probability
    pair_rot_sigma_deg: float  #: pair factor rotation std at 200 inliers, deg
    pair_trans_sigma_m: float  #: pair factor translation std at 200 inliers, m
    visual: bool  #: map-to-map factors from PnP on SIFT maps
    visual_ratio: float  #: SIFT ratio test
    visual_threshold_px: float  #: PnP RANSAC threshold, px
    visual_min_inliers: int  #: least PnP inliers kept
    visual_min_visible: float  #: candidate share of a map in the other camera
    visual_gate_px: float | None  #: match map points near their predicted position, px
    visual_max_correction_m: float  #: largest PnP disagreement with the poses, m
    visual_max_correction_deg: float  #: largest PnP disagreement with the poses, deg
    icp: bool  #: map-to-map factors from ICP
    icp_voxel_m: float  #: ICP downsampling voxel, m
    icp_max_distance_m: float  #: first ICP round's correspondence distance, m
    icp_min_overlap: float  #: candidate overlap share
    icp_min_fitness: float  #: least ICP fitness kept
    icp_max_rmse_m: float  #: largest ICP inlier RMSE kept, m
    icp_effective_points: float  #: independent constraints per ICP result
    fuse_voxel_m: float  #: global map voxel, m


@dataclass(frozen=True)
class FloorplanConfig:
    """Walls, doors and rooms from slices of the global map."""

    band_m: tuple[float, float] | str  #: wall band, m above the floor, or "auto"
    door_band_m: tuple[float, float] | str  #: door band, m above the floor, or "auto"
    door_behind_m: float  #: points this far behind a face make it open, m
    resolution_m: float  #: raster cell, m
    min_points: int  #: band points per face
    max_gap_m: float  #: split faces at longer gaps, m
    min_wall_length_m: float  #: shorter pieces dropped, m
    min_room_area_m2: float  #: smaller regions are not rooms, m^2
    close_unseen_gaps: bool  #: close wall-line gaps nothing was seen through, for rooms
    obstacle_band_m: tuple[float, float]  #: traversability: obstacle heights, m
    floor_tolerance_m: float  #: traversability: floor points' greatest height, m
    obstacle_min_points: int  #: traversability: band points an obstacle cell needs
    robot_radius_m: float  #: traversability: obstacles grow by this, m


@dataclass(frozen=True)
class MeasureConfig:
    """Distances with their uncertainty, and the objects standing in the map."""

    disparity_sigma_px: float  #: the dense matching's disparity noise, px
    object_min_height_m: float  #: lower map points are floor, m
    object_max_height_m: float | str  #: objects cut below this height, m, or "auto"
    object_wall_clearance_m: float  #: map points this close to a wall face are wall, m
    object_resolution_m: float  #: top-view raster cell, m
    object_close_m: float  #: gaps closed within an object, m
    object_min_points: int  #: map points an object needs


@dataclass(frozen=True)
class ViewpointConfig:
    """A viewpoint of the view stage."""

    x: float  #: world x, m
    y: float  #: world y, m
    z: float  #: the camera's height, m
    yaw_deg: float  #: heading, degrees counter-clockwise from +x
    pitch_deg: float  #: positive looks up, degrees
    id: str | None = None  #: its name (default v00, v01 ...)


@dataclass(frozen=True)
class ViewConfig:
    """Views of the map from where no robot stood."""

    viewpoints: tuple[ViewpointConfig, ...] | str  #: the viewpoints, or "auto"
    count: int  #: auto: how many
    seed: int  #: auto: their seed
    heights_m: tuple[float, ...]  #: auto: camera heights, in turn, m
    pitches_deg: tuple[float, ...]  #: auto: the pitch at each height, degrees
    wall_clearance_m: float  #: auto: least distance from a wall face, m


@dataclass(frozen=True)
class CameraFaultConfig:
    """A robot whose camera is degraded (applied to its renders, seeded)."""

    robot: str  #: robot id
    noise_std: float  #: extra sensor noise, grey levels (0-255)
    blur_sigma_px: float  #: defocus blur, px
    dead_pixels: float  #: share of pixels stuck black or white
    exposure_drift: float  #: exposure change, stops per minute of mission time


@dataclass(frozen=True)
class FailuresConfig:
    """The casualties: robots that die, cameras that degrade."""

    robots: tuple[FailureConfig, ...]  #: robots that fail during the mission
    cameras: tuple[CameraFaultConfig, ...]  #: degraded cameras


@dataclass(frozen=True)
class EvaluateConfig:
    """Scoring against ground truth."""

    max_backprojected_points: int  #: cap on GT-depth pixels lifted per image
    mesh_tolerance: float  #: distance to the mesh counted as consistent, m
    calibration_methods: tuple[str, ...]  #: methods compared with the configured one


@dataclass(frozen=True)
class TargetsConfig:
    """The scorecard's targets (`pipeline.evaluate.summary`)."""

    render_within_tolerance_min: float  #: least share of GT depth within tolerance
    plan_all_tasks_done: bool  #: every task that appeared is done
    calibrate_calibrated_share: float  #: least share of the stations calibrated
    calibrate_rotation_deg: float  #: largest median rotation error, deg
    calibrate_direction_deg: float  #: largest median direction error, deg
    calibrate_scale_pct: float  #: largest median scale error, %
    dense_completeness: float  #: least completeness on stereo surfaces
    dense_rms_over_theory_max: float  #: largest judged bin's trimmed RMS / theory
    dense_rms_over_theory_median: float  #: largest median of the bins' trimmed RMS / theory
    integrate_ate_ratio: float  #: largest ATE over odometry's
    integrate_map_f1: float  #: least map F1 at 10 cm
    floorplan_wall_f1: float  #: least wall-face F1 at 10 cm
    floorplan_rooms_found: float | None  #: least share of GT rooms found (None: not judged)
    floorplan_room_iou: float | None  #: least mean room IoU (None: not judged)
    measure_found_share: float | None  #: least share of GT furniture found (None: not judged)
    measure_size_error_m: float | None  #: largest median furniture size error, m (None: not)
    view_covered_share: float | None  #: least median covered share of the views in rooms
    view_psnr_db: float | None  #: least median PSNR of the views, dB
    view_ssim: float | None  #: least median SSIM of the views
    view_depth_error_m: float | None  #: largest median depth error of the views, m
    runtime_min: float  #: longest mission runtime, min


@dataclass(frozen=True)
class Config:
    """A whole run."""

    run: str  #: run name
    world: WorldConfig
    camera: CameraConfig
    plan: PlanConfig
    render: RenderConfig
    calibrate: CalibrateConfig
    sparse: SparseConfig
    dense: DenseConfig
    integrate: IntegrateConfig
    floorplan: FloorplanConfig
    measure: MeasureConfig
    view: ViewConfig
    failures: FailuresConfig
    evaluate: EvaluateConfig
    targets: TargetsConfig
    path: str = ""  #: file the config was read from

    #: folders given on the command line in place of the run's layout (`with_folders`)
    folders: tuple[tuple[str, str], ...] = ()

    def folder(self, kind: str) -> Path:
        """Where the artifacts of ``kind`` (one of `FOLDERS`) are: given, or the run's layout.

        The layout (docs/DESIGN.md, "Artifacts"): ``results/<run>/<kind>`` for world, plan,
        pairs (one folder per station), map, floorplan, metrics and benchmarks;
        ``renders/<run>`` and ``reports/<run>``.
        """
        given = dict(self.folders)
        if kind in given:
            return Path(given[kind])
        if kind not in FOLDERS:
            raise KeyError(f"unknown artifact folder {kind!r}; expected one of {FOLDERS}")
        return layout(self.run)[kind]

    def with_folders(self, **folders: str | Path | None) -> Config:
        """This config with some artifact folders given explicitly (None: the layout's)."""
        given = dict(self.folders)
        for kind, path in folders.items():
            if kind not in FOLDERS:
                raise KeyError(f"unknown artifact folder {kind!r}; expected one of {FOLDERS}")
            if path is not None:
                given[kind] = str(path)
        return dataclasses.replace(self, folders=tuple(sorted(given.items())))

    @property
    def results_dir(self) -> Path:
        """``results/<run>``."""
        return Path("results") / self.run

    @property
    def world_dir(self) -> Path:
        """The world stage's folder (``results/<run>/world``)."""
        return self.folder("world")

    @property
    def plan_dir(self) -> Path:
        """The plan stage's folder (``results/<run>/plan``)."""
        return self.folder("plan")

    @property
    def metrics_dir(self) -> Path:
        """The evaluation's folder (``results/<run>/metrics``)."""
        return self.folder("metrics")

    @property
    def pairs_dir(self) -> Path:
        """One folder per station (``results/<run>/pairs``)."""
        return self.folder("pairs")

    @property
    def map_dir(self) -> Path:
        """Pose graph, optimised poses, global map (``results/<run>/map``)."""
        return self.folder("map")

    @property
    def floorplan_dir(self) -> Path:
        """The floor plan's folder (``results/<run>/floorplan``)."""
        return self.folder("floorplan")

    @property
    def rounds_dir(self) -> Path:
        """An exploring mission's rounds (``results/<run>/rounds``, one folder per round)."""
        return self.folder("rounds")

    @property
    def renders_dir(self) -> Path:
        """One folder per station's render (``renders/<run>``)."""
        return self.folder("renders")

    @property
    def report_dir(self) -> Path:
        """The report's folder (``reports/<run>``)."""
        return self.folder("report")

    @property
    def benchmarks_dir(self) -> Path:
        """Snakemake's ``benchmark:`` files (``results/<run>/benchmarks``)."""
        return self.folder("benchmarks")


def layout(run: str) -> dict[str, Path]:
    """The artifact folders of a run, by kind (docs/DESIGN.md, "Artifacts")."""
    folders = {kind: Path("results") / run / kind for kind in FOLDERS}
    return {**folders, "renders": Path("renders") / run, "report": Path("reports") / run}


#: The artifact folders a stage's command line may give (``--world DIR`` ...).
FOLDERS = (
    "world",
    "plan",
    "renders",
    "pairs",
    "map",
    "floorplan",
    "rounds",
    "export",
    "measure",
    "query",
    "viewpoints",
    "views",
    "metrics",
    "benchmarks",
    "report",
)

#: The sections of a run config, in schema order.
SECTIONS = tuple(
    f.name for f in dataclasses.fields(Config) if f.name not in ("run", "path", "folders")
)

# ---------------------------------------------------------------- loading


@functools.cache
def load_schema() -> dict:
    """The run-configuration JSON schema (``pipeline/config.schema.yaml``), read once.

    Shared between callers, who must not change it (validation copies the defaults it fills in).
    """
    with open(SCHEMA_PATH) as f:
        return yaml.load(f, Loader=SAFE_LOADER)


def _with_defaults(validator_class):
    """A validator class that fills in ``default`` values while it validates."""
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, sub in properties.items():
                if "$ref" in sub and "default" not in sub:  # a key that is another's
                    sub = _referenced(sub["$ref"])
                if "default" in sub and name not in instance:
                    instance[name] = copy.deepcopy(sub["default"])
        yield from validate_properties(validator, properties, instance, schema)

    return jsonschema.validators.extend(validator_class, {"properties": set_defaults})


def _referenced(ref: str) -> dict:
    """The schema node a local ``$ref`` (``#/properties/dense/properties/mode``) points at."""
    node = load_schema()
    for part in ref.removeprefix("#/").split("/"):
        node = node[part]
    return node


def _key_path(error: jsonschema.ValidationError) -> str:
    parts = [str(p) if not isinstance(p, int) else f"[{p}]" for p in error.absolute_path]
    return ".".join(parts).replace(".[", "[") or "<top level>"


def validate(data: object, source: str = "config") -> dict:
    """Validate a parsed config against the schema and fill in defaults.

    Raises:
        ConfigError: naming the key path and what was expected, for the first problem found.
    """
    if not isinstance(data, dict):
        raise ConfigError(
            f"{source}: expected a mapping at the top level, got {type(data).__name__}"
        )
    for key, where in MOVED.items():
        section, _, name = key.partition(".")
        held = data.get(section)
        if section in data and (not name or isinstance(held, dict) and name in held):
            raise ConfigError(f"{source}: {key}: {where}")
    data = copy.deepcopy(data)
    schema = load_schema()
    validator = _with_defaults(jsonschema.Draft202012Validator)(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: (len(e.absolute_path), str(e.path)))
    if errors:
        first = errors[0]
        message = first.message
        if first.validator == "anyOf":  # say what the alternatives are
            message = f"{first.instance!r}: expected " + " or ".join(
                repr(alt["const"])
                if "const" in alt
                else "[min, max]"
                if alt.get("type") == "array"
                else str(alt.get("type"))
                for alt in first.validator_value
            )
        raise ConfigError(f"{source}: {_key_path(first)}: {message}")
    _check_ranges(data, source, _sections_of(data))
    return data


def _check_ranges(data: dict, source: str, sections: frozenset[str]) -> None:
    """Cross-field checks the schema cannot express (those whose sections are all given)."""
    if "view" in sections:
        view = data["view"]
        if len(view["heights_m"]) != len(view["pitches_deg"]):
            raise ConfigError(
                f"{source}: view.pitches_deg: {len(view['pitches_deg'])} pitches for "
                f"{len(view['heights_m'])} heights (view.heights_m); give one per height"
            )
        if view["viewpoints"] != "auto":
            ids = [v.get("id") or f"v{i:02d}" for i, v in enumerate(view["viewpoints"])]
            if len(set(ids)) < len(ids):
                raise ConfigError(f"{source}: view.viewpoints: duplicate ids {ids}")
    if "floorplan" in sections:
        lo, hi = data["floorplan"]["obstacle_band_m"]
        if not lo < hi:
            raise ConfigError(
                f"{source}: floorplan.obstacle_band_m: [{lo}, {hi}] must be an increasing range"
            )
    if {"floorplan", "world"} <= sections:
        mine, gt = data["floorplan"]["robot_radius_m"], data["world"]["robot_radius"]
        if mine != gt:
            raise ConfigError(
                f"{source}: floorplan.robot_radius_m: {mine} differs from world.robot_radius "
                f"{gt}; the map's traversability grid and the GT occupancy grow obstacles by "
                "the same robot"
            )
    world = data["world"]
    if "world" in sections:
        ranges = ("room_width", "room_depth", "furniture_per_room", "posters_per_room")
        for key in (*ranges, "wall_thickness", "ceiling_height", "door_height", "clutter_per_room"):
            if key not in world:
                continue
            lo, hi = _range(world[key])
            if lo > hi:
                raise ConfigError(f"{source}: world.{key}: minimum {lo} exceeds maximum {hi}")
        if world["door_width"] + 0.4 > world["room_width"][0]:
            raise ConfigError(
                f"{source}: world.door_width: {world['door_width']} m does not fit in the "
                f"narrowest room ({world['room_width'][0]} m) with 0.2 m of wall either side"
            )
        if world.get("layout") == "branched" and world["door_width"] + 0.4 > world["room_depth"][0]:
            raise ConfigError(
                f"{source}: world.room_depth: {world['room_depth'][0]} m does not fit a door "
                f"({world['door_width']} m and 0.2 m of wall either side): a branched "
                "building's first-row rooms may have a door along their depth"
            )
        if _range(world["door_height"])[1] >= _range(world["ceiling_height"])[0]:
            raise ConfigError(
                f"{source}: world.door_height: {world['door_height']} must be below "
                f"world.ceiling_height {world['ceiling_height']} (every door below every ceiling)"
            )
    if {"world", "floorplan"} <= sections:
        for key in ("band_m", "door_band_m"):
            if data["floorplan"][key] == "auto":
                continue
            lo, hi = data["floorplan"][key]
            if not 0 <= lo < hi <= _range(world["ceiling_height"])[0]:
                raise ConfigError(
                    f"{source}: floorplan.{key}: [{lo}, {hi}] must be an increasing range "
                    f"between the floor and the lowest world.ceiling_height "
                    f"{_range(world['ceiling_height'])[0]}"
                )
    if {"world", "camera"} <= sections and data["camera"]["mount_height"] >= _range(
        world["ceiling_height"]
    )[0]:
        raise ConfigError(
            f"{source}: camera.mount_height: must be below the lowest world.ceiling_height"
        )
    if "plan" not in sections:
        return
    plan = data["plan"]
    if plan["explore"]["rounds"] > 1 and plan["mode"] != "auction":
        raise ConfigError(
            f"{source}: plan.explore.rounds: exploration plans new stations, which needs "
            f"plan.mode auction"
        )
    if plan["knowledge"] != "oracle" and plan["mode"] != "auction":
        raise ConfigError(
            f"{source}: plan.knowledge: {plan['knowledge']} plans the stations and routes, "
            f"which needs plan.mode auction (manual stations are driven as listed)"
        )
    if plan["knowledge"] == "none" and (
        plan["cities"] or plan["hidden_rooms"] or plan["hidden_cities"]
    ):
        raise ConfigError(
            f"{source}: plan.knowledge: none knows no rooms, so plan.cities, "
            f"plan.hidden_rooms and plan.hidden_cities (observation points in them) must be "
            f"0, [] and 0"
        )
    if "failures" in sections:
        robots = {r["id"] for r in plan["robots"]} if plan["mode"] == "auction" else set()
        robots |= {s[side]["robot"] for s in plan["stations"] for side in ("left", "right")}
        for kind in ("robots", "cameras"):
            for i, f in enumerate(data["failures"][kind]):
                if f["robot"] not in robots:
                    raise ConfigError(
                        f"{source}: failures.{kind}[{i}].robot: {f['robot']!r} is not a robot "
                        f"of this mission ({', '.join(sorted(robots)) or 'none'})"
                    )
    ids = [s["id"] for s in plan["stations"]]
    dupes = sorted({i for i in ids if ids.count(i) > 1})
    if dupes:
        raise ConfigError(f"{source}: plan.stations: duplicate station ids {dupes}")
    for i, s in enumerate(plan["stations"]):
        if s["left"]["robot"] == s["right"]["robot"]:
            raise ConfigError(
                f"{source}: plan.stations[{i}]: left and right must be two different robots, "
                f"both are {s['left']['robot']!r}"
            )


def _range(value) -> tuple:
    """``(min, max)`` of a config range; a number is a range of one value."""
    return (value, value) if isinstance(value, int | float) else tuple(value)


def _sections_of(data: dict) -> frozenset[str]:
    """The sections a config holds: all of them, or those its ``sections`` key lists."""
    listed = data.get("sections")
    return frozenset(SECTIONS if listed is None else listed)


class AbsentSection:
    """Stands for a section a stage's config does not hold: any use of it is an error."""

    def __init__(self, name: str, source: str, given: frozenset[str]):
        self._name, self._source, self._given = name, source, given

    def __getattr__(self, key: str):
        if key.startswith("__"):
            raise AttributeError(key)
        given = ", ".join(sorted(self._given)) or "none"
        raise ConfigError(
            f"{self._source}: {self._name}.{key}: this config holds only the sections "
            f"[{given}] (see pipeline.config.STAGE_SECTIONS)"
        )


def _build(cls, data):
    """Build a (nested) frozen dataclass from validated plain data."""
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for field in dataclasses.fields(cls):
        if field.name not in data:
            continue
        kwargs[field.name] = _coerce(hints[field.name], data[field.name])
    return cls(**kwargs)


def _coerce(tp, value):
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        return _build(tp, value)
    if origin is types.UnionType:  # a range or a word ("auto")
        if value is None or isinstance(value, str):
            return value
        return _coerce(next(a for a in typing.get_args(tp) if a is not str), value)
    if origin is tuple:
        args = typing.get_args(tp)
        if isinstance(value, int | float) and args == (float, float):
            return (float(value), float(value))  # a number is a range of one value
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(args[0], v) for v in value)
        return tuple(_coerce(a, v) for a, v in zip(args, value, strict=True))
    if tp is float:
        return float(value)
    return value


def from_dict(data: object, source: str = "config") -> Config:
    """Validate plain config data and build the typed `Config`.

    Sections that a stage config's ``sections`` key leaves out become `AbsentSection`.
    """
    data = validate(data, source)
    given = _sections_of(data)
    config = _build(Config, {**data, "path": source})
    absent = {name: AbsentSection(name, source, given) for name in SECTIONS if name not in given}
    return dataclasses.replace(config, **absent) if absent else config


def load(path: str | Path) -> Config:
    """Read, validate and type a YAML run configuration.

    Raises:
        ConfigError: the file is missing, is not YAML, or does not match the schema.
    """
    return from_dict(read_yaml(path), str(path))


def read_yaml(path: str | Path) -> object:
    """The parsed content of a YAML config file.

    Raises:
        ConfigError: the file is missing or is not YAML.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: config file not found")
    try:
        with open(path) as f:
            return yaml.load(f, Loader=SAFE_LOADER)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc


def stage_config(effective: dict, stage: str) -> dict:
    """The part of a validated, defaults-filled config that ``stage`` reads.

    Raises:
        KeyError: ``stage`` is not in `STAGE_SECTIONS`.
    """
    sections = STAGE_SECTIONS[stage]
    return {
        "run": effective["run"],
        "sections": list(sections),
        **{name: effective[name] for name in sections},
    }


def dump(data: dict) -> str:
    """YAML text of a config, keys in schema order (the same config gives the same text)."""
    ordered = _in_schema_order(data, load_schema())
    return yaml.safe_dump(ordered, sort_keys=False, default_flow_style=None, width=100)


def _in_schema_order(value, schema: dict):
    if isinstance(value, list):
        items = schema.get("items", {})
        return [_in_schema_order(v, items if isinstance(items, dict) else {}) for v in value]
    if not isinstance(value, dict):
        return value
    props = (_referenced(schema["$ref"]) if "$ref" in schema else schema).get("properties", {})
    order = {k: i for i, k in enumerate(props)}
    keys = sorted(value, key=lambda k: (order.get(k, len(order)), k))
    return {k: _in_schema_order(value[k], props.get(k, {})) for k in keys}
