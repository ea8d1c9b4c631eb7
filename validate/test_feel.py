"""The executed feel grasps in MuJoCo (validate/feel.py, docs/validation.md):

    FEELGRASP=target/release/feelgrasp python -m unittest discover -s validate -p 'test_*.py'

``feelgrasp feel builtin:sphere --grasps 3 --out`` executes three feel
grasps against the mesh; its ``executed.json`` (the reached angles, the
contacts made, the servo's torques) exports to MuJoCo scenes carrying the
taxels' skin, and every executed grasp feels there: the sphere stays put
and every link that made a contact touches it. A step the execution did not
carry out whole is left out with its reason; the driver's summary counts it.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import feel  # noqa: E402
import simulate  # noqa: E402
from test_validate import binary  # noqa: E402


class ExecutedSphere(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = Path(tempfile.mkdtemp(prefix="feelgrasp-feel-"))
        cls.record = feel.feel_object(binary(), "builtin:sphere", "sphere", 3, cls.dir)
        cls.felt = cls.dir / "sphere" / "feel"
        cls.scenes = cls.dir / "sphere" / "scenes"

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_every_executed_grasp_leaves_the_sphere_put(self):
        r = self.record
        self.assertEqual(r["status"], "executed", r.get("error"))
        self.assertGreaterEqual(len(r["rows"]), 2, r["left_out"])
        self.assertEqual(len(r["rows"]) + len(r["left_out"]), 3)
        for row in r["rows"]:
            self.assertTrue(row["passed"], row)
            self.assertLess(row["closing_move"], simulate.FEEL_MOVE)
            self.assertTrue(set(row["contacts"]) <= set(row["touching"]), row)
        for lo in r["left_out"]:
            self.assertTrue(lo["kind"] and lo["reason"], lo)

    def test_the_scenes_are_the_executed_grasps_with_the_skin(self):
        executed = json.loads((self.felt / "executed.json").read_text())
        self.assertEqual(executed["schema"], "feelgrasp-plan")
        self.assertTrue(executed["hand"]["taxel_skin"])
        for g in executed["grasps"]:
            info = json.loads((self.scenes / f"grasp_{g['rank']}.json").read_text())
            self.assertEqual(info["joint_angles"],
                             [g["joint_angles"][j] for j in info["joints"]])
            self.assertEqual(info["squeeze_feel_torques"],
                             [g["squeeze"]["joint_torques"][j] for j in info["joints"]])
            xml = (self.scenes / info["scene"]).read_text()
            self.assertEqual(xml.count("_skin\""), 63)
        # The planned grasps' scenes have no skin.
        planned = self.dir / "planned"
        subprocess.run([binary(), "export", "mjcf", str(self.felt), "--out", str(planned)],
                       check=True, capture_output=True)
        self.assertNotIn("_skin\"", (planned / "grasp_1.xml").read_text())

    def test_the_summary_counts_what_was_judged(self):
        s = feel.summarise([self.record])
        self.assertEqual(s["executed"], len(self.record["rows"]))
        self.assertEqual(s["passed"], s["executed"])
        self.assertEqual(sum(s["left_out"].values()), len(self.record["left_out"]))
        self.assertIn("passed in MuJoCo", feel.markdown([self.record], s))


if __name__ == "__main__":
    unittest.main()
