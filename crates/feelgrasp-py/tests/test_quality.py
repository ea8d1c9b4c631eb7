"""quality and quality_many against the CLI's answers on the same grasps,
against analytic values, and their refusals of bad input."""

import json
import os
import threading

import numpy as np
import pytest

import feelgrasp as fg
from conftest import assert_same, cli_json, cli_lines

EXAMPLES = [e["name"] for e in cli_json("quality", "--example", "list", "--json")]


def grasp_args(echo):
    """The arguments of `quality` for the grasp the CLI echoes back."""
    points = np.array([c["point"] for c in echo["contacts"]])
    normals = np.array([c["normal"] for c in echo["contacts"]])
    mu = np.array([c["mu"] for c in echo["contacts"]])
    if np.all(mu == echo["mu"]):
        mu = echo["mu"]
    kw = dict(edges=echo["edges"], model=echo["model"], center=echo["center"],
              torque_scale=echo["torque_scale"])
    if echo["model"] == "soft":
        kw["torsion"] = echo["torsion"]
    return points, normals, mu, kw


def random_grasps(n, k=3, seed=1984):
    """`n` grasps of `k` contacts on the unit sphere, normals tilted inward
    (the family of the Rust quality bench)."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, k, 3))
    p /= np.linalg.norm(p, axis=2, keepdims=True)
    u = rng.uniform(-1, 1, size=(n, k, 3))
    d = -p + 0.6 * u
    return p, d / np.linalg.norm(d, axis=2, keepdims=True)


@pytest.mark.parametrize("name", EXAMPLES)
def test_examples_match_the_cli(name):
    cli = cli_json("quality", "--example", name, "--json")
    points, normals, mu, kw = grasp_args(cli)
    assert_same(fg.quality(points, normals, mu, **kw), cli, tol=1e-12)


def test_random_grasps_match_the_cli_one_by_one_and_as_columns():
    p, n = random_grasps(40)
    lines = "\n".join(json.dumps({"contacts": [{"point": list(a), "normal": list(b)}
                                              for a, b in zip(pi, ni)], "mu": 0.4})
                      for pi, ni in zip(p, n)) + "\n"
    cli = cli_lines("quality", "-", "--jsonl", stdin=lines)
    many = fg.quality_many(p, n, 0.4)
    for g, want in enumerate(cli):
        assert_same(fg.quality(p[g], n[g], 0.4), want, tol=1e-12, path=f"grasp {g}")
        assert many["force_closure"][g] == (want["force_closure"] is True)
        assert many["rank"][g] == want["rank"]
        for key in ["epsilon_l1", "epsilon_linf", "volume_l1", "sigma_min"]:
            assert abs(many[key][g] - want[key]) <= 1e-12 * max(1, abs(want[key])), key
        assert np.array_equal(many["singular_values"][g], want["singular_values"])
        assert many["contact_plane"][g] == want["contact_plane"]["verdict"]
    assert many["decided"].all() and many["errors"] == {}


def test_metrics_and_twist_match_the_cli(tmp_path):
    grasp = {"contacts": [{"point": [1, 0, 0], "normal": [-1, 0, 0]},
                          {"point": [-1, 0, 0], "normal": [1, 0, 0]}], "mu": 0.3}
    f = tmp_path / "g.json"
    f.write_text(json.dumps(grasp))
    cli = cli_json("quality", f, "--json", "--metrics", "screw,epsilon_l1",
                   "--twist", "0,0,1,0,0,0")
    py = fg.quality([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.3,
                    metrics=["screw", "epsilon_l1"], twist=[0, 0, 1, 0, 0, 0])
    assert_same(py, cli, tol=1e-12)


def test_analytic_three_fingers_at_120_degrees():
    # The README's grasp: force-closed, not form-closed; epsilon L1 0.2759.
    a = np.radians([0, 120, 240])
    p = np.stack([np.cos(a), np.sin(a), np.zeros(3)], axis=1)
    r = fg.quality(p, -p, 0.5, center=[0, 0, 0], torque_scale=1.0)
    assert r["force_closure"] is True and r["form_closure"] is False
    assert abs(r["epsilon_l1"] - 0.2759) < 5e-5
    assert r["singular_values"].shape == (6,)


def test_columns_follow_the_grasps_when_reordered():
    p, n = random_grasps(300, seed=7)
    order = np.random.default_rng(0).permutation(300)
    a = fg.quality_many(p, n, 0.5, metrics=["force_closure", "epsilon_l1"])
    b = fg.quality_many(p[order], n[order], 0.5, metrics=["force_closure", "epsilon_l1"])
    assert np.array_equal(a["force_closure"][order], b["force_closure"])
    assert np.array_equal(a["epsilon_l1"][order], b["epsilon_l1"])
    assert "volume_l1" not in a


def thread_cpu_seconds():
    """CPU seconds used so far by each thread of this process (Linux)."""
    tick = os.sysconf("SC_CLK_TCK")
    out = {}
    for tid in os.listdir("/proc/self/task"):
        try:
            fields = open(f"/proc/self/task/{tid}/stat").read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        out[tid] = (int(fields[11]) + int(fields[12])) / tick
    return out


@pytest.mark.skipif(os.cpu_count() < 2 or not os.path.isdir("/proc/self/task"),
                    reason="needs two cores and /proc")
def test_many_grasps_run_on_every_core_with_the_gil_released():
    p, n = random_grasps(100_000, seed=11)
    before = thread_cpu_seconds()
    done = threading.Event()
    result = {}

    def work():
        result["r"] = fg.quality_many(p, n, 0.5, metrics=["force_closure", "epsilon_l1"])
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    spins = 0
    while not done.is_set():  # runs only while the call has let go of the GIL
        spins += 1
    worker.join()
    after = thread_cpu_seconds()
    python_threads = {str(threading.get_native_id()), str(worker.native_id)}
    busy = [t for t in after
            if t not in python_threads and after[t] - before.get(t, 0.0) > 0.05]
    assert spins > 1000, "the main thread did not run during quality_many"
    # The grasps were analysed on more than one thread besides the two of
    # Python (rayon's, one per core).
    assert len(busy) >= 2, f"threads that worked besides Python's: {busy}"
    assert result["r"]["force_closure"].shape == (100_000,)


def test_threads_one_gives_the_same_columns():
    p, n = random_grasps(200, seed=3)
    a = fg.quality_many(p, n, 0.5, threads=1)
    b = fg.quality_many(p, n, 0.5)
    for key in a:
        if key != "errors":
            assert np.array_equal(a[key], b[key], equal_nan=a[key].dtype.kind == "f"), key


GOOD = np.array([[1.0, 0, 0], [-0.5, 0.8660254, 0], [-0.5, -0.8660254, 0]])


@pytest.mark.parametrize("points, normals, kw, words", [
    (GOOD[:, :2], -GOOD, {}, ["points", "(k, 3)"]),
    (GOOD, -GOOD[:2], {}, ["normals", "shape"]),
    (np.array([["a", "b", "c"]] * 3), -GOOD, {}, ["points", "dtype"]),
    (np.where(np.eye(3, dtype=bool), np.nan, GOOD), -GOOD, {}, ["points[0, 0]", "NaN"]),
    (GOOD, np.array([[-1.0, 0, 0], [0, 0, 0], [0.5, 0.8660254, 0]]), {}, ["normals[1]", "zero"]),
    (GOOD, -GOOD, {"mu": -1.0}, ["mu", "negative"]),
    (GOOD, -GOOD, {"mu": [0.5, 0.5]}, ["mu", "(3,)"]),
    (GOOD, -GOOD, {"mu": float("nan")}, ["mu", "NaN"]),
    (GOOD, -GOOD, {"metrics": ["epsilon"]}, ["metrics", "epsilon"]),
    (GOOD, -GOOD, {"model": "sticky"}, ["model"]),
    (GOOD, -GOOD, {"center": [0, 0]}, ["center"]),
    (GOOD, -GOOD, {"edges": 2}, ["edges"]),
])
def test_bad_input_is_a_value_error_naming_the_argument(points, normals, kw, words):
    with pytest.raises(ValueError) as e:
        fg.quality(points, normals, **kw)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_bad_grasp_among_many_names_its_index():
    p, n = random_grasps(5)
    n[3, 2] = 0.0
    with pytest.raises(ValueError, match=r"normals\[3, 2\]"):
        fg.quality_many(p, n)
    with pytest.raises(ValueError, match="points"):
        fg.quality_many(p[0], n[0])
