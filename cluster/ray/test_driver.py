"""Tests of the Ray driver against a local Ray instance (`ray.init()`):

- three shards run as Ray tasks and merged equal one unsharded
  `feelgrasp batch` of the same manifest, file for file, byte for byte;
- a shard whose `feelgrasp batch` is killed partway (exit 1) is submitted
  again by the driver and carries on with --resume, to the same result;
- a Ray worker that dies while running a shard has its task run again by
  Ray (max_retries), unseen by the driver;
- bad input (exit code 2) is not retried, and the driver exits with 2.

    target/ray-venv/bin/python -m unittest discover -s cluster/ray -p 'test_*.py'

FEELGRASP names the binary (default target/release/feelgrasp). Ray comes
from cluster/ray/requirements.txt (docs/batch.md, "Ray").
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import driver  # noqa: E402
import ray  # noqa: E402

MANIFEST = ["builtin:sphere", "builtin:box", "builtin:vase", "builtin:torus", "builtin:bottle"]
BATCH_ARGS = ["--top", "2"]


def binary() -> str:
    default = HERE.parent.parent / "target" / "release" / "feelgrasp"
    return str(Path(os.environ.get("FEELGRASP") or default).resolve())


def tree(folder: Path) -> dict:
    """Every file under `folder`: relative path to bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def wrapper(folder: Path, name: str, body: str) -> str:
    """An executable stand-in for feelgrasp: runs `body` (Python, with
    `args`, `real`, `marker` defined), then the real binary."""
    path = folder / name
    path.write_text(
        f"#!{sys.executable}\n"
        "import os, signal, subprocess, sys, time\n"
        f"real = {binary()!r}\n"
        "args = sys.argv[1:]\n"
        f"marker = {str(folder / (name + '.calls'))!r}\n"
        "open(marker, 'a').write(' '.join(args) + '\\n')\n"
        f"{body}\n"
        "os.execv(real, [real] + args)\n"
    )
    path.chmod(0o755)
    return str(path)


def calls(folder: Path, name: str, shard: str) -> int:
    """How many times the stand-in `name` was called for shard `shard`."""
    marker = folder / (name + ".calls")
    if not marker.exists():
        return 0
    return sum(f"--shard {shard} " in line for line in marker.read_text().splitlines())


class RayDriver(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = Path(tempfile.mkdtemp(prefix="feelgrasp-ray-"))
        cls.manifest = cls.dir / "manifest.txt"
        cls.manifest.write_text("\n".join(MANIFEST) + "\n")
        ref = cls.dir / "unsharded"
        subprocess.run([binary(), "batch", str(cls.manifest), "--out", str(ref), "--jobs", "2",
                        *BATCH_ARGS], check=True, capture_output=True)
        cls.reference = tree(ref)
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)

    @classmethod
    def tearDownClass(cls):
        ray.shutdown()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def drive(self, name, feelgrasp, extra=BATCH_ARGS):
        return driver.run(self.manifest, self.dir / name, 3, feelgrasp, extra=extra,
                          log=lambda m: None)

    def assert_same_as_unsharded(self, summary):
        self.assertIsNotNone(summary["merged"], summary)
        merged = tree(Path(summary["merged"]))
        self.assertEqual(sorted(merged), sorted(self.reference))
        for name, data in self.reference.items():
            self.assertEqual(merged[name], data, name)

    def test_shards_merged_equal_the_unsharded_batch(self):
        summary = self.drive("plain", binary())
        self.assertEqual(summary["attempts"], [1, 1, 1])
        self.assertEqual(driver.exit_code(summary), 0)
        self.assert_same_as_unsharded(summary)

    def test_a_shard_killed_partway_is_retried_and_resumed(self):
        # The first run of shard 1 is killed once it has begun writing.
        body = (
            "if '1/3' in args and open(marker).read().count('--shard 1/3') == 1:\n"
            "    p = subprocess.Popen([real] + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)\n"
            "    time.sleep(0.5)\n"
            "    p.kill(); p.wait()\n"
            "    sys.exit(1)"
        )
        summary = self.drive("killed", wrapper(self.dir, "killed_once", body))
        self.assertEqual(summary["attempts"], [1, 2, 1])
        self.assertEqual(calls(self.dir, "killed_once", "1/3"), 2)
        self.assert_same_as_unsharded(summary)

    def test_a_dead_worker_is_rerun_by_ray(self):
        # The first run of shard 2 kills the Ray worker that runs it.
        body = (
            "if '2/3' in args and open(marker).read().count('--shard 2/3') == 1:\n"
            "    os.kill(os.getppid(), signal.SIGKILL)\n"
            "    sys.exit(1)"
        )
        summary = self.drive("dead_worker", wrapper(self.dir, "kills_worker", body))
        self.assertEqual(summary["attempts"], [1, 1, 1], "Ray retried, not the driver")
        self.assertEqual(calls(self.dir, "kills_worker", "2/3"), 2)
        self.assert_same_as_unsharded(summary)

    def test_bad_input_is_not_retried(self):
        summary = self.drive("bad", binary(), extra=["--goal", "nonsense"])
        self.assertEqual(summary["attempts"], [1, 1, 1])
        self.assertEqual(summary["codes"], [2, 2, 2])
        self.assertIsNone(summary["merged"])
        self.assertEqual(driver.exit_code(summary), 2)


if __name__ == "__main__":
    unittest.main()
