"""Baustelle from Python: plan how robots build a building (docs/python.md).

The functions run the same code as the ``baustelle`` command: a keyword argument is the CLI flag
of the same name (``n_max=2`` is ``--n-max 2``, ``no_rrt=True`` is ``--no-rrt``), checked by the
same option parsing, and bad input raises :class:`InputError` with the message the CLI prints
after ``error:``.
"""

from __future__ import annotations

import json as _json
import os as _os
import shutil as _shutil
import tempfile as _tempfile

from . import _core
from ._core import (  # noqa: F401  (the public types)
    Design,
    Grasp,
    Insertion,
    InputError,
    Placement,
    Plan,
    Progress,
    RobotTrajectory,
    Statistics,
    Subgoal,
    Unplaced,
    VerifyReport,
    Violation,
    set_log_level,
)

__all__ = [
    "Design", "Grasp", "Insertion", "InputError", "Placement", "Plan", "PlanInterrupted",
    "Progress", "RobotTrajectory", "Statistics", "Subgoal", "Unplaced", "VerifyReport",
    "Violation", "generate", "inspect", "load", "plan", "read_plan", "set_log_level",
    "stability", "verify",
]


class PlanInterrupted(KeyboardInterrupt):
    """Ctrl-C (or a KeyboardInterrupt raised by the progress callback) stopped ``plan``.

    ``plan`` is the partial plan (the last committed subgoal, as a killed CLI run leaves its file;
    None when no subgoal was committed), ``out`` its file when ``out=`` was given. Either
    resumes: ``baustelle.plan(resume=e.plan)`` or ``baustelle.plan(resume=e.out)``.
    """

    def __init__(self, plan: Plan | None, out: str | None):
        super().__init__("plan interrupted" + (f"; partial plan in {out}" if out else ""))
        self.plan = plan
        self.out = out


def _flags(known, function, options):
    """options (keyword arguments) as CLI argv items; known: (flag, takes no value) pairs."""
    takes_no_value = dict(known)
    argv = []
    for key, value in options.items():
        flag = key.replace("_", "-")
        if flag not in takes_no_value:
            raise TypeError(f"{function}() got an unexpected keyword argument '{key}'")
        if value is None:
            continue
        if takes_no_value[flag]:
            if not isinstance(value, bool):
                raise TypeError(f"{function}(): {key} is a flag: give True or False")
            if value:
                argv.append("--" + flag)
            continue
        values = value if isinstance(value, (list, tuple)) else [value]
        if values:
            argv += ["--" + flag] + [_text(v) for v in values]
    return argv


def _text(value):
    """A value as the CLI would be given it (floats in their shortest round-trip form)."""
    if isinstance(value, bool):
        return str(value)  # refused as a number by the option, with its message
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, _os.PathLike):
        return _os.fspath(value)
    return str(value)


def _params(params):
    """Generator parameters (a dict, or NAME=VALUE items) as --param items."""
    if params is None:
        return []
    if isinstance(params, dict):
        return [f"{k}={_text(v)}" for k, v in params.items()]
    if isinstance(params, str):
        return [params]
    return list(params)


def load(source, name: str = "<dict>", **options) -> Design:
    """A design from a file (baustelle JSON, OBJ, COMPAS JSON) or a COMPAS/baustelle JSON dict.

    name: for a dict, what stands for its file in error messages and names the design ("a.json"
    names it "a"). Options: the CLI's reading flags (hull, planarity_fraction, overlap_fraction).
    """
    argv = _flags(_core._load_flags(), "load", options)
    if isinstance(source, dict):
        return _core._load_text(_json.dumps(source), name, argv)
    if isinstance(source, (str, _os.PathLike)):
        return _core._load_file(_os.fspath(source), argv)
    raise TypeError(f"load(): expected a path or a dict, got {type(source).__name__}")


def generate(kind: str, seed: int = 1, **params) -> Design:
    """A generated design (buga, wall, arch, dome, tower) with generator parameters as keywords."""
    return _core._generate(kind, seed, _params(params))


def inspect(design, **options) -> dict:
    """The statistics of ``baustelle inspect --json`` (a path adds its "planarity" report)."""
    if isinstance(design, Design):
        if options:
            raise TypeError("inspect(): reading options need a path, not a Design")
        return _core._inspect(design)
    argv = _flags(_core._load_flags(), "inspect", options)
    return _core._inspect_file(_os.fspath(design), argv)


def stability(design: Design, placed=None, order=None, **options) -> dict:
    """Rigid-block equilibrium (``baustelle stability --json``) of the placed parts (a list of ids
    or "P000,P001"; default: the whole design) or of every prefix of an order (a list of ids or an
    order file). Options: mu, bolt_tension, ground_bolt_tension, lateral. The report has "stands"
    and "text" (what the CLI prints) besides the JSON's keys."""
    if placed is not None and not isinstance(placed, str):
        placed = ",".join(placed)
    order_ids = []
    if order is not None and not isinstance(order, (str, _os.PathLike)):
        order_ids, order = list(order), None
    argv = _flags(_core._stability_flags(), "stability",
                  dict(options, placed=placed, order=order))
    return _core._stability(design, order_ids, argv)


def read_plan(path, design: Design | None = None) -> Plan:
    """A plan file; its design is the given one (its hash must match) or the plan's own."""
    return _core._read_plan(_os.fspath(path), design)


def plan(design=None, *, progress=None, **options) -> Plan:
    """Plans the construction of design (a Design or a path; None: --generate or --resume, else the
    default pavilion) with every ``baustelle plan`` flag as a keyword argument (seed, n_max, psi,
    no_rrt, out, resume, generate, param, ...). progress(p: Progress) is called after every
    subgoal attempt. Ctrl-C, or a KeyboardInterrupt from progress, raises PlanInterrupted with the
    resumable partial plan; another exception from progress stops the run the same way and
    propagates. Without out= the plan is written to a temporary file, removed after reading.
    resume= takes a plan file or a Plan."""
    options = dict(options)
    if options.get("no_progress"):
        progress = None
    if isinstance(design, (str, _os.PathLike)):
        options["design"] = _os.fspath(design)
        design = None
    elif design is not None and not isinstance(design, Design):
        raise TypeError(f"plan(): expected a Design or a path, got {type(design).__name__}")
    options["param"] = _params(options.get("param")) or None
    out = options.get("out")
    resume = options.get("resume")
    temporary = _tempfile.mkdtemp(prefix="baustelle-")
    try:
        if isinstance(resume, Plan):
            path = _os.path.join(temporary, "resume.json")
            resume.save(path)
            if design is None and "design" not in options:
                design = resume.design
            options["resume"] = path
            resume = path
        if out is None:
            options["out"] = _os.path.join(temporary, "plan.json")
        argv = _flags(_core._plan_flags(), "plan", options)
        result = _core._plan(design, argv, progress)
        if out is None and result.plan is not None:
            result.plan._file = ""  # the temporary file is removed below
        if result.error is not None:
            if isinstance(result.error, KeyboardInterrupt):
                raise PlanInterrupted(result.plan, out) from result.error
            raise result.error
        return result.plan
    finally:
        _shutil.rmtree(temporary, ignore_errors=True)


def verify(plan: Plan, **options) -> VerifyReport:
    """``baustelle verify`` of a plan (options: its flags: partial, no_stability, mu, max_step,
    ...), with the plan's design as held by the Plan."""
    return plan._verify(_flags(_core._verify_flags(), "verify", options))


def _export_frames(self: Plan, path, **options) -> None:
    """``baustelle export PLAN --frames path`` (options: stride, default 4, and all_poses; the
    defaults are compact, stride=1, all_poses=True the full form)."""
    self._export_frames(_os.fspath(path), _flags(_core._export_flags(), "export_frames", options))


def _export_compas(self: Plan, path) -> None:
    """``baustelle export PLAN --compas path``: the assembly with the placement order, steps and
    props as node attributes and the robots' compas_fab JointTrajectories, for compas.json_load
    (docs/plan-format.md "COMPAS export")."""
    self._export_compas(_os.fspath(path))


def _plan_verify(self: Plan, **options) -> VerifyReport:
    return verify(self, **options)


def _to_dict(self: Plan) -> dict:
    """The plan file as parsed JSON."""
    return _json.loads(self.to_json())


Plan.export_frames = _export_frames
Plan.export_compas = _export_compas
Plan.verify = _plan_verify
Plan.to_dict = _to_dict
