"""Point clouds and meshes from any PLY writer, and a clear error for a broken file."""

import numpy as np
import open3d as o3d
import plyfile
import pytest

from pipeline.io import InputError, read_ply_mesh, read_ply_points, read_ply_scalar, write_ply


def _cloud(n=50, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-3, 3, (n, 3)), rng.integers(0, 256, (n, 3), dtype=np.uint8)


def test_an_open3d_ascii_cloud_reads_as_written(tmp_path):
    xyz, rgb = _cloud()
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
    pcd.colors = o3d.utility.Vector3dVector(rgb / 255.0)
    o3d.io.write_point_cloud(str(tmp_path / "a.ply"), pcd, write_ascii=True)
    points, colours = read_ply_points(tmp_path / "a.ply")
    assert np.allclose(points, xyz, atol=1e-5) and np.array_equal(colours, rgb)


def test_a_big_endian_double_mesh_with_quads_reads_as_triangles(tmp_path):
    vertex = np.array(
        [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)],
        dtype=[("x", ">f8"), ("y", ">f8"), ("z", ">f8")],
    )
    face = np.array([([0, 1, 2, 3],)], dtype=[("vertex_indices", "O")])
    elements = [plyfile.PlyElement.describe(vertex, "vertex")]
    elements.append(plyfile.PlyElement.describe(face, "face"))
    plyfile.PlyData(elements, byte_order=">").write(str(tmp_path / "quad.ply"))
    V, F = read_ply_mesh(tmp_path / "quad.ply")
    assert np.array_equal(V, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    assert F.tolist() == [[0, 1, 2], [0, 2, 3]]
    # a cloud without colours, where colours are not needed
    points, colours = read_ply_points(tmp_path / "quad.ply", colours=False)
    assert colours is None and len(points) == 4
    with pytest.raises(InputError, match="no colours"):
        read_ply_points(tmp_path / "quad.ply")


def test_our_own_cloud_keeps_its_scalars(tmp_path):
    xyz, rgb = _cloud()
    station = np.arange(len(xyz), dtype=np.uint16)
    write_ply(tmp_path / "c.ply", xyz, colors=rgb, scalars={"station": station})
    points, colours = read_ply_points(tmp_path / "c.ply")
    assert np.allclose(points, xyz, atol=1e-6) and np.array_equal(colours, rgb)
    assert np.array_equal(read_ply_scalar(tmp_path / "c.ply", "station"), station)


@pytest.mark.parametrize(
    "content, message",
    [
        (None, "not found"),
        (b"hello\n", "not a readable PLY"),
        ("truncated", "not a readable PLY"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n", "no x"),
        (b"ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no vertex element"),
    ],
)
def test_a_broken_ply_is_a_clear_error_naming_the_file(tmp_path, content, message):
    path = tmp_path / "broken.ply"
    if content == "truncated":
        xyz, rgb = _cloud(1000)
        write_ply(path, xyz, colors=rgb)
        path.write_bytes(path.read_bytes()[:5000])
    elif content is not None:
        path.write_bytes(content)
    with pytest.raises(InputError, match=message) as err:
        read_ply_points(path)
    assert str(path) in str(err.value)
