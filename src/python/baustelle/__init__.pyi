# Type stubs of the package baustelle (docs/python.md). Defaults written `...` are the CLI's:
# `baustelle plan --help` shows them. tests/python/test_baustelle.py checks that plan()'s keywords
# here are exactly the flags of `baustelle plan`.
import os
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np
import numpy.typing as npt

_Path = str | os.PathLike[str]
_Ids = Sequence[str] | str

class InputError(ValueError):
    """The CLI's one-line error (FILE: PLACE: PROBLEM, or --OPTION: ...)."""

    file: str
    where: str

class PlanInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped plan(): the resumable partial plan (None before the first subgoal)."""

    plan: Plan | None
    out: str | None
    def __init__(self, plan: Plan | None, out: str | None) -> None: ...

class Design:
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def file(self) -> str | None: ...
    @property
    def origin(self) -> dict | None: ...
    @property
    def ids(self) -> list[str]: ...
    @property
    def ground_parts(self) -> list[str]: ...
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """(parts, 3): each part's target position in the world, m."""
    @property
    def masses(self) -> npt.NDArray[np.float64]: ...
    def vertices(self, part: str) -> npt.NDArray[np.float64]:
        """(vertices, 3): the part's vertices at its target, world frame, m."""
    def neighbours(self, part: str) -> list[str]: ...
    def to_json(self) -> str:
        """The design as baustelle-design JSON."""
    def save(self, path: str) -> None: ...
    def __len__(self) -> int: ...

class Progress:
    placed: int
    total: int
    subgoal: int
    n_h: int
    elapsed: float
    eta: float
    message: str

class RobotTrajectory:
    name: str
    urdf: str
    tool: str
    joints: list[str]
    lower: list[float]
    upper: list[float]
    times: npt.NDArray[np.float64]
    """(samples,): s, the plan's time grid."""
    q: npt.NDArray[np.float64]
    """(samples, joints): joint values, rad or m, in the order of joints."""

class Grasp:
    part: str
    robot: str
    t_begin: float
    t_end: float
    p_HP: list[float]
    q_HP: list[float]
    subgoal: int

class Insertion:
    direction: list[float]
    distance: float
    t_begin: float

class Placement:
    part: str
    t: float
    subgoal: int
    insertion: Insertion | None

class Subgoal:
    index: int
    n_h: int
    parts: list[str]
    skeleton: str
    t_begin: float
    t_end: float
    psi: float
    bound_used: str
    failed_horizons: list[int]
    seconds: float

class Unplaced:
    part: str
    reason: str

class Statistics:
    parts_placed: int
    parts_total: int
    subgoals: int
    nlp_instances: int
    nlp_restarted_percent: float
    motion_problems: int
    rrt_percent: float
    n_h: list[int]
    logic_stab_seconds: float
    pose_seconds: float
    seq_seconds: float
    rrt_full_seconds: float
    total_seconds: float

class Violation:
    t: float
    kind: str
    parts: str
    message: str

class VerifyReport:
    ok: bool
    violations: list[Violation]
    num_violations: int
    parts_placed: int
    parts_total: int
    complete: bool
    min_distance: float
    seconds: float
    def to_dict(self) -> dict: ...
    def __bool__(self) -> bool: ...

class Plan:
    @property
    def complete(self) -> bool: ...
    @property
    def seed(self) -> int: ...
    @property
    def options(self) -> dict: ...
    @property
    def design(self) -> Design: ...
    @property
    def file(self) -> str | None: ...
    @property
    def order(self) -> list[str]:
        """Part ids in placement order."""
    @property
    def times(self) -> npt.NDArray[np.float64]: ...
    @property
    def robots(self) -> dict[str, RobotTrajectory]:
        """"crane" and "mobile"."""
    @property
    def grasps(self) -> list[Grasp]: ...
    @property
    def placements(self) -> list[Placement]: ...
    @property
    def subgoals(self) -> list[Subgoal]: ...
    @property
    def unplaced(self) -> list[Unplaced]: ...
    @property
    def statistics(self) -> Statistics: ...
    def to_json(self) -> str:
        """Exactly the plan file's text (docs/plan-format.md)."""
    def to_dict(self) -> dict: ...
    def save(self, path: str) -> None: ...
    def verify(self, **options: object) -> VerifyReport: ...
    def export_frames(
        self, path: _Path, *, stride: int = ..., only_moving: bool = ..., all_poses: bool = ...
    ) -> None: ...
    def export_compas(self, path: _Path) -> None:
        """The plan for COMPAS (compas_assembly Assembly, compas_fab JointTrajectories)."""

def set_log_level(level: str) -> None:
    """debug, info, warning (the default), error or off: the planner's messages on stderr."""

def load(source: _Path | Mapping[str, object], name: str = "<dict>", *, hull: bool = ...,
         planarity_fraction: float = ..., overlap_fraction: float = ...) -> Design: ...
def generate(kind: str, seed: int = 1, **params: float) -> Design: ...
def inspect(design: Design | _Path, *, hull: bool = ..., planarity_fraction: float = ...,
            overlap_fraction: float = ...) -> dict: ...
def stability(design: Design, placed: _Ids | None = None, order: Sequence[str] | _Path | None = None,
              *, mu: float = ..., bolt_tension: float = ..., ground_bolt_tension: float = ...,
              lateral: float = ...) -> dict: ...
def read_plan(path: _Path, design: Design | None = None) -> Plan: ...
def plan(
    design: Design | _Path | None = None,
    *,
    progress: Callable[[Progress], object] | None = None,
    out: _Path | None = None,
    resume: _Path | Plan | None = None,
    generate: str | None = None,
    param: Mapping[str, float] | Iterable[str] | None = None,
    design_seed: int = ...,
    seed: int = ...,
    threads: int = ...,
    psi: str = ...,
    stability: str = ...,
    n_max: int = ...,
    expansions: int = ...,
    min_candidates: int = ...,
    epsilon: float = ...,
    max_candidates: int = ...,
    rrt_iterations: int = ...,
    rrt_retry_iterations: int = ...,
    retry_restarts: int = ...,
    rrt_resolution: float = ...,
    part_scale: float = ...,
    min_insertion_up: float = ...,
    min_insertion_angle: float = ...,
    mu: float = ...,
    bolt_tension: float = ...,
    ground_bolt_tension: float = ...,
    prop_capacity: float = ...,
    prop_max_length: float = ...,
    prop_radius: float = ...,
    prop_event_seconds: float = ...,
    robot_margin: float = ...,
    placing_margin: float = ...,
    gripper_margin: float = ...,
    part_margin: float = ...,
    contact_tolerance: float = ...,
    insertion_distance: float = ...,
    max_insertion_distance: float = ...,
    insertion_slices: int = ...,
    n_t: int = ...,
    phase_duration: float = ...,
    max_restarts: int = ...,
    no_rrt: bool = ...,
    crane: str = ...,
    mobile: str = ...,
    domain: str = ...,
    no_progress: bool = ...,
) -> Plan: ...
def verify(
    plan: Plan,
    *,
    json: str | None = ...,
    partial: bool = ...,
    require_stable: bool = ...,
    no_stability: bool = ...,
    mu: float = ...,
    bolt_tension: float = ...,
    ground_bolt_tension: float = ...,
    position_tolerance: float = ...,
    angle_tolerance: float = ...,
    touch_tolerance: float = ...,
    penetration_tolerance: float = ...,
    contact_tolerance: float = ...,
    robustness: int = ...,
    robustness_error: Sequence[float] = ...,
    robustness_seed: int = ...,
    max_step: float = ...,
    max_angle_step: float = ...,
    max_messages: int = ...,
    quiet: bool = ...,
) -> VerifyReport: ...
