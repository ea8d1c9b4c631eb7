"""plan and feel against `feelgrasp plan|feel --json --no-timings` on the
same object, hand and seed: the same plan, number for number."""

import pytest

import feelgrasp as fg
from conftest import assert_same, cli_json


@pytest.mark.parametrize("mesh, kw, flags", [
    ("builtin:sphere", dict(seed=3), ["--seed", "3"]),
    ("builtin:box", dict(goal="hold", top=3, mu=0.6), ["--goal", "hold", "--top", "3", "--mu", "0.6"]),
    ("builtin:mug", dict(goal="manipulate", keep_free="handle", weights={"epsilon": 0.5}),
     ["--goal", "manipulate", "--keep-free", "handle", "--weights", "epsilon=0.5"]),
])
def test_plans_match_the_cli(mesh, kw, flags):
    cli = cli_json("plan", mesh, "--json", "--no-timings", *flags)
    py = fg.plan(mesh, timings=False, **kw)
    assert_same(py, cli)
    assert len(py["grasps"]) > 0


def test_plan_of_a_hand_object_and_a_urdf_hand(tmp_path):
    cli_json("hand", "export-urdf", tmp_path, "--hand", "barrett_like", "--json")
    urdf = next(tmp_path.glob("*.urdf"))
    cli = cli_json("plan", "builtin:box", "--hand", urdf, "--json", "--no-timings", "--top", "1")
    assert_same(fg.plan("builtin:box", hand=fg.Hand.from_urdf(urdf), timings=False, top=1), cli)
    assert_same(fg.plan("builtin:box", hand=str(urdf), timings=False, top=1), cli)


def test_feel_matches_the_cli():
    cli = cli_json("feel", "builtin:sphere", "--grasps", "2", "--json", "--no-timings")
    assert_same(fg.feel("builtin:sphere", grasps=2, timings=False), cli)


def test_bad_plan_input(tmp_path):
    with pytest.raises(ValueError, match="hand: nohand"):
        fg.plan("builtin:sphere", hand="nohand")
    with pytest.raises(FileNotFoundError, match="mesh"):
        fg.plan(tmp_path / "none.stl")
    with pytest.raises(ValueError, match="goal"):
        fg.plan("builtin:sphere", goal="lick")
    with pytest.raises(ValueError, match="min_force"):
        fg.plan("builtin:sphere", min_force=-1.0)
    with pytest.raises(ValueError, match="mu: expected a number"):
        fg.plan("builtin:sphere", mu="lots")
    with pytest.raises(ValueError, match="mesh.*across"):
        fg.plan("builtin:sphere", units="mm")
    with pytest.raises(ValueError, match="task"):
        fg.plan("builtin:sphere", task=[[0, 0, 1, 0, 0, 0]])
    with pytest.raises(TypeError, match="'seeed'"):
        fg.plan("builtin:sphere", seeed=1)
    with pytest.raises(ValueError, match="grasps"):
        fg.feel("builtin:sphere", grasps=0)
    with pytest.raises(ValueError, match="goal"):
        fg.feel("builtin:sphere", goal="hold")
