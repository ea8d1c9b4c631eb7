"""feelgrasp: grasp analysis and planning for multi-fingered hands.

After Bajcsy, McCarthy and Trinkle, "Feeling by Grasping" (1984). The
functions do what the ``feelgrasp`` command line does and answer with the
same keys and the same numbers as its ``--json`` output; every list of
floats there is a ``float64`` numpy array here.

- :func:`quality` -- the restraint analysis of one grasp (``feelgrasp quality``);
  :func:`quality_many` -- of many, in parallel, as columns.
- :func:`analyze` -- the object's description (``feelgrasp analyze``).
- :class:`Hand` -- the hand: ``Hand.pamh()``, ``Hand.from_urdf(path)``,
  ``hand.info()``, ``hand.fk(q)``, ``hand.ik(...)`` (``feelgrasp hand``).
- :func:`plan` -- grasps and the elimination report (``feelgrasp plan``);
  :func:`feel` -- grasps carried out, what the taxels felt (``feelgrasp feel``).

Meshes are a path, ``"builtin:NAME"``, a vertex array with a face array,
or a trimesh mesh. Bad input raises ``ValueError`` (``FileNotFoundError``
for a missing file) naming the argument. Units are SI.
See docs/python.md.
"""

from ._native import (
    Hand,
    __version__,
    analyze,
    feel,
    plan,
    quality,
    quality_many,
)

__all__ = [
    "Hand",
    "__version__",
    "analyze",
    "feel",
    "plan",
    "quality",
    "quality_many",
]
