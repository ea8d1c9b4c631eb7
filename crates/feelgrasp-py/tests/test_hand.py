"""Hand against `feelgrasp hand info|fk|ik --json` for the same hand and
request, the URDF round trip, and the refusals."""

import numpy as np
import pytest

import feelgrasp as fg
from conftest import assert_same, cli_json

Q = [0, 0.3, 0.2, 0.5, 0.4, 0.5, 0.4]


@pytest.mark.parametrize("name", ["pamh", "barrett_like"])
def test_info_matches_the_cli(name):
    hand = fg.Hand.builtin(name)
    assert_same(hand.info(resolution=0.004), cli_json("hand", "info", "--hand", name, "--json"))
    assert hand.dof == len(hand.joints)


def test_fk_matches_the_cli():
    hand = fg.Hand.pamh()
    q = ",".join(map(str, Q))
    assert_same(hand.fk(np.array(Q)), cli_json("hand", "fk", "--joints", q, "--json"))
    assert_same(hand.fk(), cli_json("hand", "fk", "--json"))


@pytest.mark.parametrize("args, kw", [
    (["--finger", "1", "--target", "0,-0.014,0.091"], dict(finger=1, target=[0, -0.014, 0.091])),
    (["--finger", "0", "--target", "0.2,0,0"], dict(finger=0, target=[0.2, 0, 0])),
    (["--finger", "1", "--target", "0,-0.014,0.091", "--normal", "0,0,1"],
     dict(finger=1, target=[0, -0.014, 0.091], normal=[0, 0, 1])),
    (["--finger", "2", "--contact", "0.0,0.03,0.1", "--normal", "0,-1,0"],
     dict(finger=2, contact=[0.0, 0.03, 0.1], normal=[0, -1, 0])),
    (["--finger", "2", "--contact", "0.0,0.03,0.1", "--normal", "0,-1,0", "--pad", "any"],
     dict(finger=2, contact=[0.0, 0.03, 0.1], normal=[0, -1, 0], pad="any")),
])
def test_ik_matches_the_cli(args, kw):
    hand = fg.Hand.pamh()
    assert_same(hand.ik(**kw), cli_json("hand", "ik", *args, "--json"))


def test_ik_undoes_fk():
    hand = fg.Hand.pamh()
    # Finger 1's tip (the end of its last digit's core) at Q.
    tip = hand.fk(Q)["links"]
    tip = next(link for link in tip if link["name"] == "f1_tip")["position"]
    answer = hand.ik(1, tip)
    assert answer["reached"]
    assert any(np.allclose(s["joints"][3:5], Q[3:5], atol=1e-9) for s in answer["solutions"])


def test_dls_hand_matches_the_cli():
    hand = fg.Hand.builtin("barrett_like")
    cli = cli_json("hand", "ik", "--hand", "barrett_like", "--finger", "1",
                   "--target", "0.05,0.02,0.12", "--json")
    assert_same(hand.ik(1, [0.05, 0.02, 0.12]), cli)


def test_urdf_round_trip_matches_the_cli(tmp_path):
    cli_json("hand", "export-urdf", tmp_path, "--json")
    urdf = tmp_path / "pamh.urdf"
    hand = fg.Hand.from_urdf(urdf)
    q = ",".join(map(str, Q))
    assert_same(hand.fk(Q), cli_json("hand", "fk", "--hand", urdf, "--joints", q, "--json"))
    # The same hand as the built-in: the same link frames.
    builtin = {l["name"]: l["position"] for l in fg.Hand.pamh().fk(Q)["links"]}
    for link in hand.fk(Q)["links"]:
        if link["name"] in builtin:
            assert np.allclose(link["position"], builtin[link["name"]], atol=1e-12)


def test_bad_hand_input(tmp_path):
    hand = fg.Hand.pamh()
    with pytest.raises(ValueError, match=r"q.*\(7,\)"):
        hand.fk([0, 1])
    with pytest.raises(ValueError, match=r"q\[2\].*NaN"):
        hand.fk([0, 0, float("nan"), 0, 0, 0, 0])
    with pytest.raises(ValueError, match="finger 5"):
        hand.ik(5, [0, 0, 0.1])
    with pytest.raises(ValueError, match="target"):
        hand.ik(1, [0, 0])
    with pytest.raises(FileNotFoundError, match="path"):
        fg.Hand.from_urdf(tmp_path / "none.urdf")
    with pytest.raises(FileNotFoundError, match="params"):
        fg.Hand.pamh(tmp_path / "none.json")
    with pytest.raises(ValueError, match="hand: nohand"):
        fg.Hand.builtin("nohand")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name=")
    with pytest.raises(ValueError, match="bad.urdf"):
        fg.Hand.from_urdf(bad)
