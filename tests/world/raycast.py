"""Rays cast from a building's free floor: which faces they hit first."""

import numpy as np


def front_face_hits(vertices, faces, grid, origin, resolution, points=40, rays=200, seed=0):
    """(every ray hit, share of first hits on a face turned toward the ray's origin).

    Rays start 0.4 m above ``points`` free cells of the occupancy grid, in random
    directions. Mitsuba's diffuse BSDF is one-sided: every face a camera sees must
    point at the free space.
    """
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(
        o3d.core.Tensor(np.asarray(vertices, np.float32)),
        o3d.core.Tensor(np.asarray(faces, np.uint32)),
    )
    iy, ix = np.nonzero(grid == 0)
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(ix), points, replace=False)
    starts = np.stack(
        [
            origin[0] + (ix[pick] + 0.5) * resolution,
            origin[1] + (iy[pick] + 0.5) * resolution,
            np.full(points, 0.4),
        ],
        1,
    )
    dirs = rng.normal(size=(points, rays, 3))
    dirs /= np.linalg.norm(dirs, axis=2, keepdims=True)
    cast = np.concatenate([np.repeat(starts[:, None], rays, 1), dirs], axis=2).reshape(-1, 6)
    hit = scene.cast_rays(o3d.core.Tensor(cast.astype(np.float32)))
    facing = (hit["primitive_normals"].numpy() * cast[:, 3:]).sum(axis=1)
    return bool(np.isfinite(hit["t_hit"].numpy()).all()), float((facing < 0).mean())
