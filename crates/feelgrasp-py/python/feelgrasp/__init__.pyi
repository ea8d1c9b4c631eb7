"""Type stubs of feelgrasp (the native module re-exported by the package)."""

import os
from typing import Any, Literal, Mapping, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
Path = Union[str, "os.PathLike[str]"]
#: A mesh: a file (OBJ, STL, PLY), ``"builtin:NAME"``, a vertex array
#: (with ``faces``), or any object with ``vertices`` and ``faces`` (trimesh).
MeshLike = Union[Path, ArrayLike, Any]
Metric = Literal[
    "screw", "rank", "form_closure", "force_closure", "force_closure_exact",
    "contact_plane", "epsilon_l1", "epsilon_linf", "volume_l1", "sigma",
]

class QualityColumns(TypedDict, total=False):
    """What `quality_many` returns: entry g of each column for grasp g."""
    mu: FloatArray
    torque_scale: FloatArray
    center: FloatArray  # (n, 3)
    rank: npt.NDArray[np.int64]  # -1 where not computed
    mutually_contrary: npt.NDArray[np.bool_]
    equilibrium: npt.NDArray[np.bool_]
    form_closure: npt.NDArray[np.bool_]
    force_closure: npt.NDArray[np.bool_]
    force_closure_exact: npt.NDArray[np.bool_]
    contact_plane: npt.NDArray[np.str_]  # "" where the plane test does not apply
    contact_plane_margin: FloatArray
    epsilon_l1: FloatArray
    epsilon_linf: FloatArray
    volume_l1: FloatArray
    sigma_min: FloatArray
    singular_values: FloatArray  # (n, 6)
    decided: npt.NDArray[np.bool_]
    errors: dict[int, list[str]]

def quality(
    points: ArrayLike,
    normals: ArrayLike,
    mu: float | ArrayLike | None = None,
    *,
    edges: int | None = None,
    model: Literal["hard", "soft", "frictionless"] | None = None,
    torsion: float | None = None,
    center: ArrayLike | None = None,
    torque_scale: float | None = None,
    metrics: Sequence[Metric] | None = None,
    twist: ArrayLike | None = None,
    time_limit: float | None = None,
) -> dict[str, Any]:
    """The restraint analysis of one grasp: `points` (k, 3) on the object,
    inward `normals` (k, 3), friction `mu` (one, or one per contact; default
    0.5). The dict of `feelgrasp quality --json` for the same grasp, lists
    of floats as numpy arrays."""

def quality_many(
    points: ArrayLike,
    normals: ArrayLike,
    mu: float | ArrayLike | None = None,
    *,
    edges: int | None = None,
    model: Literal["hard", "soft", "frictionless"] | None = None,
    torsion: float | None = None,
    center: ArrayLike | None = None,
    torque_scale: float | None = None,
    metrics: Sequence[Metric] | None = None,
    time_limit: float | None = None,
    threads: int | None = None,
) -> QualityColumns:
    """The analysis of n grasps of k contacts (`points`, `normals`:
    (n, k, 3); `mu` one number or (n, k)), in parallel on `threads`
    threads (default one per core) with the GIL released: one column per
    figure."""

def analyze(
    mesh: MeshLike,
    faces: ArrayLike | None = None,
    *,
    units: Literal["m", "cm", "mm"] = "m",
    scale: float = 1.0,
    density: float | None = None,
    site_spacing: float = 0.02,
    max_sites: int = 200,
    max_poses: int | None = None,
    seed: int = 0,
) -> dict[str, Any]:
    """The object's description: the dict of `feelgrasp analyze --json`."""

class Hand:
    """A hand model: the PAMH, a built-in, or one read from URDF."""
    @staticmethod
    def pamh(params: Path | None = None) -> Hand:
        """The paper's hand, with the built-in or a file's parameters."""
    @staticmethod
    def builtin(name: Literal["pamh", "barrett_like"] | str) -> Hand:
        """A built-in hand by name."""
    @staticmethod
    def from_urdf(path: Path, side: Path | None = None) -> Hand:
        """A hand from URDF and its side file (default FILE.hand.json)."""
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joints(self) -> list[dict[str, Any]]:
        """The independent joints, model order: name, lower, upper."""
    @property
    def unresolved_meshes(self) -> list[str]: ...
    def info(self, resolution: float = 0.004) -> dict[str, Any]:
        """The dict of `feelgrasp hand info --json`."""
    def fk(self, q: ArrayLike | None = None) -> dict[str, Any]:
        """Link frames and taxels for joints `q`: `feelgrasp hand fk --json`."""
    def ik(
        self,
        finger: int,
        target: ArrayLike | None = None,
        *,
        normal: ArrayLike | None = None,
        contact: ArrayLike | None = None,
        pad: ArrayLike | Literal["any"] | None = None,
        pad_name: str | None = None,
        tolerance: float = 1e-6,
        normal_tolerance: float = 0.1,
        taxel: str | None = None,
    ) -> dict[str, Any]:
        """Joint angles reaching `target` (or touching `contact` with the
        finger's surface): `feelgrasp hand ik --json`."""

def plan(
    mesh: MeshLike,
    faces: ArrayLike | None = None,
    *,
    hand: Hand | str = "pamh",
    goal: Literal["feel", "hold", "manipulate"] = "feel",
    mu: float | None = None,
    model: Literal["hard", "soft", "frictionless"] | None = None,
    torsion: float | None = None,
    rest: int | None = None,
    top: int | None = None,
    seed: int | None = None,
    payload: float | None = None,
    max_width: float | None = None,
    min_force: float | None = None,
    max_force: float | None = None,
    keep_free: str | None = None,
    task: ArrayLike | None = None,
    disturbance: float | None = None,
    felt: Sequence[Mapping[str, Any]] | ArrayLike | None = None,
    weights: Mapping[str, float] | None = None,
    oversample: int | None = None,
    exhaustive: bool = False,
    timings: bool = True,
    units: Literal["m", "cm", "mm"] = "m",
    scale: float = 1.0,
    density: float | None = None,
    mass: float | None = None,
) -> dict[str, Any]:
    """Grasps of the object and the elimination report: the dict of
    `feelgrasp plan --json` for the same settings."""

def feel(
    mesh: MeshLike,
    faces: ArrayLike | None = None,
    *,
    grasps: int = 3,
    felt_radius: float = 0.01,
    hand: Hand | str = "pamh",
    **settings: Any,
) -> dict[str, Any]:
    """Feel grasps carried out against the mesh and what the taxels felt:
    the dict of `feelgrasp feel --json` (settings as for `plan`)."""
