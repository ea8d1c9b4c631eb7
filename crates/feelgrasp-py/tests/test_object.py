"""analyze against `feelgrasp analyze --json` on the same meshes: a
built-in, a file, the same mesh as arrays and as a trimesh mesh."""

import numpy as np
import pytest

import feelgrasp as fg
from conftest import assert_same, cli_json


def write_obj(path, vertices, faces):
    """An OBJ file whose numbers read back as the very same floats."""
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices.tolist()]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces.tolist()]
    path.write_text("\n".join(lines) + "\n")


def octahedron(r=0.03):
    v = r * np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return v, f


@pytest.mark.parametrize("name", ["builtin:vase", "builtin:torus"])
def test_builtins_match_the_cli(name):
    assert_same(fg.analyze(name), cli_json("analyze", name, "--json"))


def test_a_file_and_its_arrays_match_the_cli(tmp_path):
    v, f = octahedron()
    path = tmp_path / "octa.obj"
    write_obj(path, v, f)
    cli = cli_json("analyze", path, "--json", "--units", "mm", "--density", "800", "--seed", "3")
    assert_same(fg.analyze(str(path), units="mm", density=800, seed=3), cli)
    assert_same(fg.analyze(path, units="mm", density=800, seed=3), cli)  # os.PathLike
    arrays = fg.analyze(v, f, units="mm", density=800, seed=3)
    assert arrays["name"] == "arrays"
    cli["name"] = "arrays"
    cli["mesh_report"] = arrays["mesh_report"]  # its notes name the source
    assert_same(arrays, cli)


def test_analytic_octahedron():
    # Volume of the regular octahedron of circumradius r: 4 r^3 / 3.
    v, f = octahedron(0.03)
    a = fg.analyze(v, f, density=1000)
    assert abs(a["volume"] - 4 / 3 * 0.03**3) < 1e-15
    assert abs(a["mass"] - 1000 * a["volume"]) < 1e-15
    assert np.allclose(a["center_of_mass"], 0, atol=1e-15)


def test_a_trimesh_mesh_is_accepted():
    trimesh = pytest.importorskip("trimesh")
    v, f = octahedron()
    tm = trimesh.Trimesh(vertices=v, faces=f, process=False)
    a, b = fg.analyze(tm), fg.analyze(v, f)
    assert a["name"] == "trimesh"
    a["name"] = b["name"] = ""
    a["mesh_report"] = b["mesh_report"]
    assert_same(a, b)


def test_bad_meshes_name_the_argument(tmp_path):
    v, f = octahedron()
    with pytest.raises(FileNotFoundError, match="mesh"):
        fg.analyze(tmp_path / "missing.stl")
    with pytest.raises(ValueError, match=r"faces\[1, 0\]"):
        fg.analyze(v, np.array([[0, 1, 2], [7, 1, 2]]))
    with pytest.raises(ValueError, match="faces.*integer"):
        fg.analyze(v, f.astype(float))
    with pytest.raises(ValueError, match=r"vertices\[2, 1\].*NaN"):
        fg.analyze(np.where(np.arange(18).reshape(6, 3) == 7, np.nan, v), f)
    with pytest.raises(ValueError, match="vertices.*shape"):
        fg.analyze(v[:, :2], f)
    with pytest.raises(ValueError, match="faces"):
        fg.analyze(v)
    with pytest.raises(ValueError, match="units"):
        fg.analyze("builtin:vase", units="inch")
    with pytest.raises(ValueError, match="unknown built-in"):
        fg.analyze("builtin:teapot")
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match="bad.obj"):
        fg.analyze(bad)
