"""Mitsuba 3: variant selection, scene and sensors from ``world.json``, RGB and GT depth.

Mitsuba is imported lazily, after the LLVM library has been chosen, because
Dr.Jit reads ``DRJIT_LIBLLVM_PATH`` when its LLVM backend starts.
"""

from __future__ import annotations

import glob
import logging
import os
import re
import zlib
from pathlib import Path

import numpy as np

from pipeline import conventions as cv
from pipeline.io import declare_read, space_doors

log = logging.getLogger(__name__)

OTHER_ROOM_LIGHT_WEIGHT = 0.05  # relative sampling weight of lights outside the cameras' rooms
MIN_LLVM_MAJOR = 16  # libLLVM 14 and 15 crash Dr.Jit's JIT on these machines
LLVM_SEARCH = (
    "/usr/lib/x86_64-linux-gnu/libLLVM-*.so*",
    "/usr/lib/aarch64-linux-gnu/libLLVM-*.so*",
    "/usr/lib/llvm-*/lib/libLLVM*.so*",
    "/usr/lib/x86_64-linux-gnu/libLLVM.so.*",
    "/usr/lib/aarch64-linux-gnu/libLLVM.so.*",
)


def _llvm_major(path: str) -> int | None:
    m = re.search(r"(?:libLLVM-|llvm-|libLLVM\.so\.)(\d+)", path)
    return int(m.group(1)) if m else None


def find_libllvm() -> str | None:
    """Path of a libLLVM that Dr.Jit can use (major version >= 16), newest first."""
    env = os.environ.get("DRJIT_LIBLLVM_PATH")
    if env and os.path.isfile(env):
        major = _llvm_major(env)
        if major is None or major >= MIN_LLVM_MAJOR:
            return env
        log.warning(
            "DRJIT_LIBLLVM_PATH=%s is libLLVM %d, older than %d: ignored",
            env,
            major,
            MIN_LLVM_MAJOR,
        )
    found = []
    for pattern in LLVM_SEARCH:
        for path in glob.glob(pattern):
            major = _llvm_major(path)
            if major is not None and major >= MIN_LLVM_MAJOR and os.path.isfile(path):
                found.append((major, path))
    return max(found)[1] if found else None


_ACTIVE: str | None = None


def select_variant(requested: str = "auto"):
    """Import Mitsuba with the requested variant and return the module.

    ``auto`` takes ``llvm_ad_rgb`` when a usable libLLVM is found and falls back to
    ``scalar_rgb`` (about 4x slower) with a logged warning otherwise.
    """
    global _ACTIVE
    variant = requested
    if requested in ("auto", "llvm_ad_rgb"):
        llvm = find_libllvm()
        if llvm is not None:
            os.environ["DRJIT_LIBLLVM_PATH"] = llvm
            variant = "llvm_ad_rgb"
        elif requested == "llvm_ad_rgb":
            raise RuntimeError(
                f"render.variant llvm_ad_rgb needs libLLVM >= {MIN_LLVM_MAJOR} "
                "(apt-get install libllvm19)"
            )
        else:
            log.warning(
                "no libLLVM >= %d found: rendering with scalar_rgb (about 4x slower)",
                MIN_LLVM_MAJOR,
            )
            variant = "scalar_rgb"
    import mitsuba as mi

    if _ACTIVE != variant:
        try:
            mi.set_variant(variant)
        except (ImportError, AttributeError, RuntimeError) as exc:
            if requested != "auto" or variant == "scalar_rgb":
                raise
            log.warning(
                "Mitsuba variant %s unavailable (%s): falling back to scalar_rgb", variant, exc
            )
            variant = "scalar_rgb"
            mi.set_variant(variant)
        _ACTIVE = variant
        log.info(
            "Mitsuba %s, variant %s%s",
            mi.__version__,
            variant,
            f" (libLLVM {os.environ.get('DRJIT_LIBLLVM_PATH')})"
            if variant.startswith("llvm")
            else "",
        )
    return mi


def rooms_at(world: dict, points_xy) -> set[str]:
    """Ids of the rooms (or the corridor) whose floor or door opening holds any of the points."""
    found = set()
    for room in world["rooms"]:
        for rect in (room["rect"], *(d["rect"] for d in space_doors(room))):
            x0, y0, x1, y1 = rect
            if any(x0 <= x <= x1 and y0 <= y <= y1 for x, y in points_xy):
                found.add(room["id"])
    return found


def _files_of(node) -> list[str]:
    """The ``filename`` values anywhere in a Mitsuba scene dict (its meshes, its textures)."""
    if not isinstance(node, dict):
        return []
    own = [node["filename"]] if isinstance(node.get("filename"), str) else []
    return own + [f for value in node.values() for f in _files_of(value)]


def scene_dict(world: dict, world_dir: Path, focus_rooms: set[str] | None = None) -> dict:
    """Mitsuba scene description of a world record.

    One PLY shape per textured material, one rectangle area emitter per ceiling
    light. Lights outside ``focus_rooms`` (the rooms the cameras stand in) get a
    sampling weight of `OTHER_ROOM_LIGHT_WEIGHT`: importance sampling, so the
    image converges to the same value with far less noise than uniform light
    selection, which wastes most samples on lights behind walls.

    Plain data: transforms are 4x4 arrays, which `Renderer` hands to Mitsuba.
    """
    scene = {"type": "scene"}
    for light in world["lights"]:
        cx, cy, z = light["center"]
        sx, sy = light["size"]
        focused = not focus_rooms or light["room"] in focus_rooms
        scene[light["id"]] = {
            "type": "rectangle",
            # the square [-1, 1]^2 faces +z; flipped it shines down, as the GT quad does
            "to_world": np.array(
                [[sx / 2, 0, 0, cx], [0, -sy / 2, 0, cy], [0, 0, -1, z], [0, 0, 0, 1]], dtype=float
            ),
            "emitter": {
                "type": "area",
                "radiance": {"type": "rgb", "value": float(light["radiance"])},
                "sampling_weight": 1.0 if focused else OTHER_ROOM_LIGHT_WEIGHT,
            },
        }
    for name, mat in sorted(world["materials"].items()):
        scene[name] = {
            "type": "ply",
            "filename": str(world_dir / mat["part"]),
            "face_normals": True,
            "bsdf": {
                "type": "diffuse",
                "reflectance": {
                    "type": "bitmap",
                    "filename": str(world_dir / mat["texture"]),
                    "wrap_mode": "repeat" if mat.get("repeat", True) else "clamp",
                    "filter_type": "bilinear",
                },
            },
        }
    return scene


def sensor_dict(
    T_world_cam: np.ndarray,
    hfov_deg: float,
    width: int,
    height: int,
    spp: int,
    near_clip: float,
    depth_pass: bool = False,
    sampler: str = "ldsampler",
) -> dict:
    """Perspective sensor at an OpenCV camera pose.

    The depth pass samples each pixel exactly once at its centre (stratified,
    no jitter) so GT depth belongs to the pixel centre, as `conventions` assumes.
    """
    import mitsuba as mi

    to_world = mi.ScalarTransform4f(cv.mitsuba_to_world(T_world_cam).tolist())
    sampler = (
        {"type": "stratified", "sample_count": 1, "jitter": False}
        if depth_pass
        else {"type": sampler, "sample_count": spp}
    )
    return {
        "type": "perspective",
        "fov": float(hfov_deg),
        "fov_axis": "x",
        "near_clip": float(near_clip),
        "far_clip": 1000.0,
        "to_world": to_world,
        "film": {
            "type": "hdrfilm",
            "width": int(width),
            "height": int(height),
            "rfilter": {"type": "box"},
            "pixel_format": "luminance" if depth_pass else "rgb",
        },
        "sampler": sampler,
    }


def linear_to_srgb8(rgb: np.ndarray, exposure: float = 1.0) -> np.ndarray:
    """Linear radiance (H, W, 3) to 8-bit sRGB with the standard transfer curve."""
    x = np.clip(np.asarray(rgb, dtype=np.float64) * exposure, 0.0, 1.0)
    srgb = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)
    return np.round(srgb * 255.0).astype(np.uint8)


def denoise(rgb: np.ndarray, albedo: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Linear radiance (H, W, 3) denoised by Intel Open Image Denoise (CPU, HDR ``RT`` filter).

    Guided by the albedo, in [0, 1], and the shading normal, in [-1, 1].
    """
    import pyoidn

    out = pyoidn.denoise(
        np.ascontiguousarray(rgb, dtype=np.float32),
        albedo=np.ascontiguousarray(albedo, dtype=np.float32),
        normal=np.ascontiguousarray(normal, dtype=np.float32),
        hdr=True,
    )
    return np.maximum(np.asarray(out, dtype=np.float32), 0.0)


def _with_transforms(mi, desc):
    """Copy of a scene description with 4x4 arrays under ``to_world`` made Mitsuba transforms."""
    if isinstance(desc, dict):
        return {
            k: mi.ScalarTransform4f(np.asarray(v).tolist())
            if k == "to_world" and isinstance(v, np.ndarray)
            else _with_transforms(mi, v)
            for k, v in desc.items()
        }
    return desc


def image_seed(render_seed: int, station: str, side: str) -> int:
    """The sampler seed of one image: a fixed hash of the render seed, station and side.

    Every image gets its own noise, and the same image always the same: the hash does
    not depend on the process (Python's ``hash`` of a string does) nor on what else is
    rendered. A sum of character codes would give ``s01`` and ``s10`` one seed.
    """
    return zlib.crc32(f"{render_seed}/{station}/{side}".encode())


class Renderer:
    """A loaded scene that renders RGB and GT z-depth from OpenCV camera poses.

    A render is a pure function of the scene, the viewpoint, the sample count and the
    seed, whatever the thread count and whatever the process rendered before: Dr.Jit
    splits the wavefront into fixed blocks, so the threads change nothing. The one
    thing that did change the noise is Mitsuba's scene optimisation (``load_dict``'s
    ``optimize``), which lists the shapes, and with them the area lights, in a
    different order at every load; light sampling then maps the same random number to
    another light. The scene has no duplicate objects for it to merge, so it is off.
    """

    def __init__(
        self,
        scene: dict,
        variant: str = "auto",
        max_depth: int = 4,
        sampler: str = "ldsampler",
        threads: int | None = None,
        denoiser: str = "none",
    ):
        if denoiser not in ("none", "oidn"):
            raise ValueError(f"denoiser: expected 'none' or 'oidn', got {denoiser!r}")
        self.denoiser = denoiser
        self.mi = select_variant(variant)
        self.variant = self.mi.variant()
        self.sampler = sampler
        if threads is not None:
            import drjit as dr

            dr.set_thread_count(int(threads))
        for path in _files_of(scene):  # Mitsuba opens them in C++
            declare_read(path)
        self.scene = self.mi.load_dict(_with_transforms(self.mi, scene), optimize=False)
        self.path = self.mi.load_dict({"type": "path", "max_depth": int(max_depth)})
        self.depth = self.mi.load_dict({"type": "aov", "aovs": "dd:depth"})
        self.guides = (  # the denoiser's albedo and normal pass
            self.mi.load_dict({"type": "aov", "aovs": "albedo:albedo,nn:sh_normal"})
            if denoiser == "oidn"
            else None
        )

    def rgb(self, T_world_cam, hfov_deg, width, height, spp, near_clip, seed=0) -> np.ndarray:
        """(H, W, 3) float32 linear radiance, denoised if the renderer was made so."""
        sensor = self.mi.load_dict(
            sensor_dict(T_world_cam, hfov_deg, width, height, spp, near_clip, sampler=self.sampler)
        )
        img = self.mi.render(self.scene, sensor=sensor, integrator=self.path, spp=spp, seed=seed)
        rgb = np.array(img, dtype=np.float32)[..., :3]
        if self.denoiser == "none":
            return rgb
        # OIDN's guides: albedo and shading normal through the same pixel samples, so they
        # are anti-aliased like the colour (a pass without lighting, a tenth of its cost)
        guides = np.array(
            self.mi.render(self.scene, sensor=sensor, integrator=self.guides, spp=spp, seed=seed),
            dtype=np.float32,
        )
        return denoise(rgb, guides[..., :3], guides[..., 3:6])

    def z_depth(self, T_world_cam, K, hfov_deg, width, height, near_clip) -> np.ndarray:
        """(H, W) float32 GT z-depth at pixel centres, metres, 0 where no surface."""
        sensor = self.mi.load_dict(
            sensor_dict(T_world_cam, hfov_deg, width, height, 1, near_clip, True)
        )
        dist = np.array(self.mi.render(self.scene, sensor=sensor, integrator=self.depth, spp=1))[
            ..., 0
        ]
        return cv.ray_distance_to_z_depth(dist, K, near_clip)
