"""File formats shared by the stages, and all-or-nothing output directories.

JSON with a schema field, PLY meshes and clouds, images and depth maps.
"""

from __future__ import annotations

import atexit
import contextlib
import json
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np

SCHEMA_VERSION = 1


class InputError(ValueError):
    """An input file is missing, corrupt or of the wrong form."""


#: a folder: each ``colony`` process writes there which files it read (`log_reads`)
READ_LOG_ENV = "COLONY_READ_LOG"


def declare_read(path: str | Path) -> None:
    """Tell the read log of a file a library reads outside Python's ``open``.

    OpenCV, Open3D and Mitsuba open their files in C++, where the log's audit hook
    cannot see them; their readers here announce each path instead.
    """
    sys.audit("colony.read", os.fspath(path))


def _opens_to_read(mode, flags) -> bool:
    """Whether an ``open`` audit event may read the file's content.

    ``open()`` gives the file's normalised mode (``r``, ``r+``, ``w+``, ``a+`` ...),
    ``os.open`` no mode and its flags. A file opened to be truncated or created anew
    (``w``, ``w+``, ``x``) holds nothing to read.
    """
    if isinstance(mode, str):
        return "r" in mode or mode.startswith("a") and "+" in mode
    flags = flags or 0
    return (flags & os.O_ACCMODE) != os.O_WRONLY and not flags & (os.O_TRUNC | os.O_EXCL)


def log_reads(folder: str | Path) -> None:
    """Record every file this process reads; at exit write them to ``folder/<pid>.json``.

    The record holds the command line (``argv``), the working folder (``cwd``, at exit)
    and the absolute paths of the files read (``read``): every ``open`` that may read a
    file (an audit hook, PEP 578) and every `declare_read`. Not seen: existence checks
    and folder listings (no such events), folders opened (left out), and processes
    this one starts (none of the stages does). The workflow's tests hold the records
    against the files each job declares (docs/DESIGN.md).
    """
    folder = Path(folder).resolve()
    read: set[str] = set()

    def hook(event: str, args: tuple) -> None:
        if event not in ("open", "colony.read"):
            return
        try:
            if event == "open":
                path, mode, flags = args
                if isinstance(path, int) or path is None or not _opens_to_read(mode, flags):
                    return  # a file descriptor (logged when opened), or a write
                path = os.fsdecode(path)
            else:
                path = args[0]
            path = os.path.abspath(path)
            if not os.path.isdir(path):
                read.add(path)
        except Exception:  # the hook must never break the open it watches
            return

    def write() -> None:
        record = {"argv": sys.argv, "cwd": os.getcwd(), "read": sorted(read)}
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{os.getpid()}.json").write_text(json.dumps(record, indent=1))

    sys.addaudithook(hook)
    atexit.register(write)


def _to_plain(obj):
    if isinstance(obj, dict):
        return {str(k): _to_plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_to_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _to_plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        raise ValueError(f"refusing to write a non-finite number ({obj}) to JSON")
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: str | Path, data: dict) -> None:
    """Write ``data`` as indented JSON with a leading ``"schema"`` field (atomic rename)."""
    path = Path(path)
    payload = {"schema": SCHEMA_VERSION, **{k: v for k, v in data.items() if k != "schema"}}
    text = json.dumps(_to_plain(payload), indent=1, allow_nan=False) + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def read_json_plain(path: str | Path) -> dict:
    """Read a JSON object from a file (a user's input, with or without a schema field).

    Raises:
        InputError: naming the file and what is wrong with it.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: file not found")
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: not valid JSON: {exc}") from exc
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def read_json(path: str | Path) -> dict:
    """Read a JSON artifact of a stage, checking that it has a known schema.

    Raises:
        InputError: naming the file and what is wrong with it.
    """
    data = read_json_plain(path)
    if data.get("schema") != SCHEMA_VERSION:
        raise InputError(f'{path}: expected "schema": {SCHEMA_VERSION}')
    return data


@contextlib.contextmanager
def staged_outputs(out_dir: str | Path, replace_dir: bool = False) -> Iterator[Path]:
    """Write a stage's outputs into a scratch directory, publish them only on success.

    On success every file written under the yielded directory replaces its
    namesake in ``out_dir`` (or, with ``replace_dir``, the whole of ``out_dir``,
    for a directory the stage owns alone); on an exception the scratch directory
    is removed and ``out_dir`` is left as it was, so a failed stage leaves no
    partial output.
    """
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        yield scratch
    except BaseException:
        shutil.rmtree(scratch, ignore_errors=True)
        raise
    if replace_dir and out_dir.exists():
        shutil.rmtree(out_dir)
    out_dir.mkdir(exist_ok=True)
    for src in sorted(scratch.rglob("*")):
        if src.is_file():
            dst = out_dir / src.relative_to(scratch)
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.replace(src, dst)
    shutil.rmtree(scratch, ignore_errors=True)


def write_ply(
    path: str | Path,
    vertices: np.ndarray,
    faces: np.ndarray | None = None,
    uv: np.ndarray | None = None,
    normals: np.ndarray | None = None,
    colors: np.ndarray | None = None,
    scalars: dict[str, np.ndarray] | None = None,
) -> None:
    """Write a binary little-endian PLY mesh or point cloud.

    Args:
        path: output file.
        vertices: (N, 3) positions, metres.
        faces: optional (M, 3) int triangle indices.
        uv: optional (N, 2) texture coordinates (``u``, ``v`` properties).
        normals: optional (N, 3) vertex normals.
        colors: optional (N, 3) uint8 RGB.
        scalars: optional per-vertex properties, name to (N,) array of uint8, uint16,
            int32 or float32 (``uchar``, ``ushort``, ``int``, ``float``); viewers that
            do not know them skip them.
    """
    vertices = np.asarray(vertices, dtype="<f4")
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise ValueError(f"vertices: expected (N, 3), got {vertices.shape}")
    n = len(vertices)
    columns = [("x", "y", "z")]
    blocks = [vertices]
    for names, arr in ((("nx", "ny", "nz"), normals), (("u", "v"), uv)):
        if arr is not None:
            arr = np.asarray(arr, dtype="<f4")
            if arr.shape != (n, len(names)):
                raise ValueError(f"{names}: expected ({n}, {len(names)}), got {arr.shape}")
            columns.append(names)
            blocks.append(arr)
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {n}"]
    header += [f"property float {c}" for names in columns for c in names]
    dtype = [(c, "<f4") for names in columns for c in names]
    if colors is not None:
        colors = np.asarray(colors, dtype=np.uint8)
        if colors.shape != (n, 3):
            raise ValueError(f"colors: expected ({n}, 3), got {colors.shape}")
        header += ["property uchar red", "property uchar green", "property uchar blue"]
        dtype += [("red", "u1"), ("green", "u1"), ("blue", "u1")]
    extra = {}
    for name, arr in (scalars or {}).items():
        arr = np.asarray(arr)
        if arr.shape != (n,) or arr.dtype.str.lstrip("<|") not in PLY_SCALARS:
            raise ValueError(f"{name}: expected ({n},) of {sorted(PLY_SCALARS)}, got {arr.dtype}")
        header.append(f"property {PLY_SCALARS[arr.dtype.str.lstrip('<|')]} {name}")
        dtype.append((name, arr.dtype.newbyteorder("<")))
        extra[name] = arr
    if faces is not None:
        faces = np.asarray(faces, dtype="<i4")
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise ValueError(f"faces: expected (M, 3), got {faces.shape}")
        if len(faces) and (faces.min() < 0 or faces.max() >= n):
            raise ValueError("faces: index out of range")
        header += [f"element face {len(faces)}", "property list uchar int vertex_indices"]
    header.append("end_header")
    record = np.empty(n, dtype=dtype)
    floats = np.hstack(blocks)
    for i, (name, _) in enumerate(d for d in dtype if d[1] == "<f4"):
        record[name] = floats[:, i]
    if colors is not None:
        record["red"], record["green"], record["blue"] = colors.T
    for name, arr in extra.items():
        record[name] = arr
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(record.tobytes())
        if faces is not None:
            face_rec = np.empty(len(faces), dtype=[("n", "u1"), ("i", "<i4", (3,))])
            face_rec["n"] = 3
            face_rec["i"] = faces
            f.write(face_rec.tobytes())


#: the per-vertex scalar types `write_ply` writes: numpy's to PLY's names
PLY_SCALARS = {"u1": "uchar", "u2": "ushort", "i4": "int", "f4": "float"}


def read_ply_vertices(path: str | Path) -> np.ndarray:
    """The vertex records of a PLY, one field per numeric property.

    Fields: ``x``, ``y``, ``z``, then whatever else the file has (``nx`` ..., ``red`` ...,
    the scalars `write_ply` writes), in native byte order.
    """
    return _read_ply(path)[0]


def read_ply_scalar(path: str | Path, name: str) -> np.ndarray | None:
    """The per-vertex property ``name`` of a PLY (None: absent)."""
    vert = read_ply_vertices(path)
    return np.asarray(vert[name]) if name in (vert.dtype.names or ()) else None


def _read_ply(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """The vertex records and (M, 3) triangles of any PLY (ASCII or binary, either endian).

    Polygons of more than three corners are split into fans; vertex properties that are
    lists are left out.

    Raises:
        InputError: naming the file: missing, not a PLY, truncated or without x, y, z.
    """
    import plyfile

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: file not found")
    errors = (plyfile.PlyParseError, ValueError, EOFError, UnicodeDecodeError, IndexError)
    try:  # triangles read as one block; any other faces one by one
        ply = plyfile.PlyData.read(str(path), known_list_len={"face": {"vertex_indices": 3}})
    except errors:
        try:
            ply = plyfile.PlyData.read(str(path))
        except errors as exc:
            raise InputError(f"{path}: not a readable PLY file: {exc}") from exc
    names = [e.name for e in ply.elements]
    if "vertex" not in names:
        raise InputError(f"{path}: the PLY has no vertex element (it has {names})")
    raw = ply["vertex"].data
    fields = [n for n in raw.dtype.names or () if raw.dtype[n].shape == () and n != "vertex"]
    fields = [n for n in fields if raw.dtype[n].kind in "iuf"]
    missing = [c for c in ("x", "y", "z") if c not in fields]
    if missing:
        raise InputError(f"{path}: the vertices have no {', '.join(missing)} property")
    vert = np.empty(len(raw), dtype=[(n, raw.dtype[n].newbyteorder("=")) for n in fields])
    for n in fields:
        vert[n] = raw[n]
    faces = np.zeros((0, 3), np.int64)
    if "face" in names:
        face = ply["face"].data
        key = next((k for k in ("vertex_indices", "vertex_index") if k in face.dtype.names), None)
        if key is None:
            raise InputError(f"{path}: the faces have no vertex_indices property")
        lists = face[key]
        if lists.dtype != object:  # the triangles' block
            faces = np.asarray(lists, np.int64).reshape(-1, 3)
        else:
            tris = [
                np.stack([np.full(len(p) - 2, p[0]), p[1:-1], p[2:]], axis=1)
                for p in (np.asarray(f, np.int64) for f in lists)
                if len(p) >= 3
            ]
            faces = np.concatenate(tris) if tris else faces
        if len(faces) and (faces.min() < 0 or faces.max() >= len(vert)):
            raise InputError(f"{path}: a face names a vertex that is not there")
    return vert, faces


def read_ply_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read the vertices (N, 3) and triangles (M, 3) of a PLY mesh.

    Raises:
        InputError: the file is missing or not a readable PLY.
    """
    vert, faces = _read_ply(path)
    return np.stack([vert["x"], vert["y"], vert["z"]], axis=1).astype(np.float64), faces


def read_ply_points(path: str | Path, colours: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Read the points (N, 3) and uint8 colours (N, 3) of any PLY point cloud.

    Args:
        path: the cloud (ASCII or binary; Open3D's, plyfile's, `write_ply`'s).
        colours: whether the colours are needed; if not, a cloud without them gives None.

    Raises:
        InputError: the file is missing, not a readable PLY, or has no colours when needed.
    """
    vert, _ = _read_ply(path)
    xyz = np.stack([vert["x"], vert["y"], vert["z"]], axis=1).astype(np.float64)
    if not {"red", "green", "blue"} <= set(vert.dtype.names):
        if colours:
            raise InputError(f"{path}: the point cloud has no colours (red, green, blue)")
        return xyz, None
    rgb = np.stack([vert["red"], vert["green"], vert["blue"]], axis=1)
    if rgb.dtype.kind == "f":  # colours in [0, 1]
        rgb = np.clip(np.rint(rgb * 255.0), 0, 255)
    elif rgb.dtype.itemsize > 1:  # 16-bit colours
        rgb = np.rint(rgb.astype(np.float64) * 255.0 / 65535.0)
    return xyz, rgb.astype(np.uint8)


def read_open3d_cloud(path: str | Path):
    """A PLY point cloud as an ``open3d.geometry.PointCloud`` (empty if the file has no points)."""
    import open3d as o3d

    declare_read(path)
    return o3d.io.read_point_cloud(str(path))


def read_image(path: str | Path) -> np.ndarray:
    """Read an 8-bit image as (H, W, 3) uint8 RGB.

    Raises:
        InputError: the file is missing or cannot be decoded.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: image not found")
    declare_read(path)
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise InputError(f"{path}: cannot decode image (corrupt or not an image)")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def read_view_image(sdir: str | Path, side: str, cameras: dict) -> np.ndarray:
    """A station's ``left.png`` or ``right.png`` as (H, W, 3) uint8 RGB, checked against its K.

    The intrinsics in ``cameras.json`` hold for one image size only: an image of
    another size would be matched with the wrong focal length and principal point
    and fail later as "too few inliers", or not fail at all.

    Raises:
        InputError: the image is missing, corrupt, or not the size ``cameras.json`` gives.
    """
    path = Path(sdir) / f"{side}.png"
    img = read_image(path)
    w, h = int(cameras[side]["width"]), int(cameras[side]["height"])
    if img.shape[:2] != (h, w):
        raise InputError(
            f"{path}: image is {img.shape[1]}x{img.shape[0]} px, but the intrinsics in "
            f"{Path(sdir) / 'cameras.json'} are for {w}x{h} px"
        )
    return img


def write_image(path: str | Path, rgb: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 RGB or (H, W) grey image (PNG by extension)."""
    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim not in (2, 3):
        raise ValueError(f"image: expected uint8 (H, W[, 3]), got {rgb.dtype} {rgb.shape}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    img = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR) if rgb.ndim == 3 else rgb
    if not cv2.imwrite(str(path), img):
        raise OSError(f"{path}: could not write image")


def read_depth(path: str | Path) -> np.ndarray:
    """Read a float32 (H, W) z-depth ``.npy`` (0 = invalid).

    Raises:
        InputError: the file is missing, corrupt, or not a 2-D float array.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: depth map not found")
    try:
        depth = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise InputError(f"{path}: cannot read depth map: {exc}") from exc
    if depth.ndim != 2 or depth.dtype.kind != "f":
        raise InputError(f"{path}: expected a 2-D float depth map, got {depth.dtype} {depth.shape}")
    return depth.astype(np.float32, copy=False)


# ---------------------------------------------------------------- ground truth apart
#
# What the robots know and what only the simulator knows live in separate files: the
# estimators read ``stations.json`` and ``cameras.json`` (priors, intrinsics, bounds); the
# GT poses are in ``stations_gt.json`` and ``cameras_gt.json`` (laid out the same way) and
# the GT depth in ``<side>_depth_gt.npy``, which only render (the simulator), evaluation
# and the report (which shows the GT depth beside the estimate) open.

SIDES = ("left", "right")
#: Per-viewpoint keys that are ground truth.
TRUTH_KEYS = ("pose", "T_world_cam", "mount", "floor_tilt_deg")


def _split_views(record: dict) -> tuple[dict, dict]:
    known = {k: v for k, v in record.items() if k not in SIDES}
    truth = {k: v for k, v in record.items() if k in ("id", "station")}
    for side in SIDES:
        view = record[side]
        known[side] = {k: v for k, v in view.items() if k not in TRUTH_KEYS}
        truth[side] = {k: v for k, v in view.items() if k in TRUTH_KEYS or k == "robot"}
    return known, truth


def _merge_truth(known: dict, truth: dict, path: Path) -> dict:
    merged = dict(known)
    for side in SIDES:
        if truth.get(side, {}).get("robot") != known[side].get("robot"):
            raise InputError(f"{path}: its {side} robot differs from the estimators' file")
        merged[side] = {**known[side], **truth[side]}
    return merged


def write_stations(out_dir: str | Path, camera: dict, stations: list[dict]) -> None:
    """``stations.json`` (what the robots know) and ``stations_gt.json`` (their GT poses)."""
    known, truth = zip(*(_split_views(s) for s in stations), strict=True) if stations else ((), ())
    write_json(Path(out_dir) / "stations.json", {"camera": camera, "stations": list(known)})
    write_json(Path(out_dir) / "stations_gt.json", {"stations": list(truth)})


def read_stations(plan_dir: str | Path, truth: bool = False) -> dict:
    """``stations.json``; with ``truth`` (simulator and evaluation only) the GT poses merged in.

    Raises:
        InputError: a file is missing or the two do not list the same stations.
    """
    plan = read_json(Path(plan_dir) / "stations.json")
    if not truth:
        return plan
    gt_path = Path(plan_dir) / "stations_gt.json"
    gt = {s["id"]: s for s in read_json(gt_path)["stations"]}
    if set(gt) != {s["id"] for s in plan["stations"]}:
        raise InputError(f"{gt_path}: does not list the stations of stations.json")
    plan["stations"] = [_merge_truth(s, gt[s["id"]], gt_path) for s in plan["stations"]]
    return plan


def write_cameras(station_dir: str | Path, record: dict) -> None:
    """``cameras.json`` (intrinsics, priors, bounds) and ``cameras_gt.json`` (GT poses)."""
    known, truth = _split_views(record)
    for side in SIDES:  # the GT file is laid out like cameras.json, intrinsics included
        truth[side] = {**{k: record[side][k] for k in ("K", "width", "height")}, **truth[side]}
    write_json(Path(station_dir) / "cameras.json", known)
    write_json(Path(station_dir) / "cameras_gt.json", truth)


def read_cameras(station_dir: str | Path, truth: bool = False) -> dict:
    """A station's ``cameras.json``; with ``truth`` (evaluation only) the GT poses merged in.

    Raises:
        InputError: a file is missing or corrupt.
    """
    cams = read_json(Path(station_dir) / "cameras.json")
    if truth:
        gt_path = Path(station_dir) / "cameras_gt.json"
        cams = _merge_truth(cams, read_json(gt_path), gt_path)
    return cams


def gt_depth_path(station_dir: str | Path, side: str) -> Path:
    """The GT z-depth map of one view (render writes it, evaluation reads it)."""
    return Path(station_dir) / f"{side}_depth_gt.npy"


def write_depth(path: str | Path, depth: np.ndarray) -> None:
    """Write a float32 (H, W) z-depth ``.npy`` (0 = invalid), read back by `read_depth`."""
    _write_map(path, depth, "depth")


def write_disparity(path: str | Path, disparity: np.ndarray) -> None:
    """Write a float32 (H, W) disparity ``.npy`` in pixels (NaN = invalid)."""
    _write_map(path, disparity, "disparity")


def _write_map(path: str | Path, values: np.ndarray, what: str) -> None:
    values = np.asarray(values, dtype=np.float32)
    if values.ndim != 2:
        raise ValueError(f"{what}: expected (H, W), got {values.shape}")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    np.save(path, values)


# ---------------------------------------------------------------- arrays between stages

MATCH_ARRAYS = ("keypoints_left", "keypoints_right", "matches", "inliers")


def write_arrays(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """Write named arrays to a compressed ``.npz`` (read back by `read_arrays`)."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)


def read_arrays(path: str | Path, need: tuple[str, ...] = (), what: str = "arrays") -> dict:
    """The named arrays of an ``.npz`` written by `write_arrays`.

    Raises:
        InputError: missing, unreadable, or without the arrays in ``need``.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: {what} file not found")
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (ValueError, OSError, EOFError) as exc:
        raise InputError(f"{path}: cannot read {what}: {exc}") from exc
    missing = sorted(set(need) - set(data))
    if missing:
        raise InputError(f"{path}: missing arrays {missing}")
    return data


def read_matches(path: str | Path) -> dict:
    """The arrays of a ``matches.npz`` (calibrate's keypoints, matches and inliers).

    Raises:
        InputError: missing, unreadable, or without the expected arrays.
    """
    return read_arrays(path, MATCH_ARRAYS, "matches (run the calibrate stage first)")


def read_station(station_dir: str | Path) -> dict:
    """A station's render as the estimators see it: ``cameras.json``, the images, ``K``.

    Returns ``cameras``, ``rgb`` and ``grey`` (per side) and ``K``.

    Raises:
        InputError: the renders are missing, corrupt, or not the size of their intrinsics.
    """
    cams = read_cameras(station_dir)
    rgb = {s: read_view_image(station_dir, s, cams) for s in SIDES}
    grey = {s: cv2.cvtColor(rgb[s], cv2.COLOR_RGB2GRAY) for s in rgb}
    return {"cameras": cams, "rgb": rgb, "grey": grey, "K": np.array(cams["left"]["K"])}


#: ``mask.png`` (dense stage): where ``depth.npy`` came from stereo, and from the floor-plane test
STEREO_MASK_VALUE = 255
FLOOR_MASK_VALUE = 128


def read_mask(path: str | Path) -> np.ndarray:
    """A dense ``mask.png`` as (H, W) uint8: `STEREO_MASK_VALUE`, `FLOOR_MASK_VALUE` or 0."""
    return read_image(path)[..., 0]


def read_map_scales(map_dir: str | Path) -> dict[str, float]:
    """Each mapped pair's scale as integrate fused its cloud (absent: 1).

    From ``integrate.json``: the pose graph's where it gave one, else the robots'
    heights'. A run without a map gives none.
    """
    path = Path(map_dir) / "integrate.json"
    if not path.is_file():
        return {}
    info = read_json(path)
    return {**info.get("pair_scales_from_heights", {}), **info.get("pair_scales_from_graph", {})}


def mapped_clouds(map_dir: str | Path, pairs_dir: str | Path) -> Iterator[tuple]:
    """Each mapped station's dense cloud as integrate placed it.

    Yields ``(station, points in its left camera at the map's scale, the same in the
    world, colours)`` for the stations of ``integrate.json``'s ``stations_in_map``, at
    the optimised left pose of ``poses.json``.
    """
    info = read_json(Path(map_dir) / "integrate.json")
    views = read_json(Path(map_dir) / "poses.json")["views"]
    scales = read_map_scales(map_dir)
    for sid in info["stations_in_map"]:
        pts, colours = read_ply_points(Path(pairs_dir) / sid / "dense.ply")
        pts = pts * scales.get(sid, 1.0)
        T = np.asarray(views[f"{sid}/left"], dtype=np.float64)
        yield sid, pts, pts @ T[:3, :3].T + T[:3, 3], colours


def write_occupancy(path: str | Path, grid: np.ndarray, origin, resolution: float) -> None:
    """Write an occupancy grid ``.npz``: ``grid``, ``origin`` and ``resolution``.

    ``grid`` has rows along y and columns along x, ``origin`` is the world x-y of cell
    (0, 0), ``resolution`` the cell side in metres (`pipeline.conventions.world_to_grid`).
    """
    arrays = {"grid": grid, "origin": np.asarray(origin, np.float64)}
    write_arrays(path, {**arrays, "resolution": np.float64(resolution)})


def read_occupancy(path: str | Path) -> dict:
    """An occupancy grid written by `write_occupancy`: ``grid``, ``origin``, ``resolution``.

    Raises:
        InputError: missing, unreadable, or not such a grid.
    """
    data = read_arrays(path, ("grid", "origin", "resolution"), "occupancy grid")
    return {**data, "resolution": float(data["resolution"])}


# ------------------------------------------------------------ world.json's spaces


def space_kind(space: dict) -> str:
    """A world.json space's kind: "room", "corridor" or "hall" (older records: by id)."""
    return space.get("kind", "corridor" if space["id"] == "corridor" else "room")


def space_doors(space: dict) -> list[dict]:
    """A world.json room's doors, each ``{"rect", "into", "normal"}``.

    ``normal`` is a unit vector from the room into the space beyond. A record from
    before rooms had several doors has one, onto the corridor, its normal read off which
    side of the room it is on.
    """
    if "doors" in space:
        return space["doors"]
    if space.get("door") is None:
        return []
    x0, y0, x1, y1 = space["door"]
    rx0, ry0, rx1, ry1 = space["rect"]
    normal = (0, 1) if y0 >= ry1 - 1e-6 else (0, -1) if y1 <= ry0 + 1e-6 else None
    if normal is None:
        normal = (1, 0) if x0 >= rx1 - 1e-6 else (-1, 0)
    return [{"rect": space["door"], "into": "corridor", "normal": list(normal)}]
