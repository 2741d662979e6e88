"""The Python module against the CLI (docs/python.md): the same plan for the same seed, the same
error messages, the progress callback, Ctrl-C leaving a resumable plan. Run by ctest (python.pytest,
label e2e) with PYTHONPATH=build/python and BAUSTELLE_CLI=the built CLI; by hand:
    PYTHONPATH=build/python BAUSTELLE_CLI=build/bin/baustelle python3 -m pytest tests/python
"""
import ast
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

import baustelle

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("BAUSTELLE_CLI", str(ROOT / "build" / "bin" / "baustelle"))
# The small wall of tests/cli/plan_cli.sh: 10 bricks, a few seconds to plan.
WALL = {"bricks": 3, "courses": 3}
WALL_FLAGS = ["--generate", "wall", "--param", "bricks=3", "--param", "courses=3"]
SEED = 3


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True, cwd=ROOT)


def same_plan(a, b):
    """scripts/same-plan.py: the same plan number for number, "seconds" keys aside."""
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "same-plan.py"), str(a), str(b)],
                          capture_output=True).returncode == 0


@pytest.fixture(scope="module")
def cli_plan(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "plan.json"
    r = cli("-q", "plan", *WALL_FLAGS, "--seed", str(SEED), "--out", str(path))
    assert r.returncode == 0, r.stderr
    return path


@pytest.fixture(scope="module")
def py_plan(tmp_path_factory):
    path = tmp_path_factory.mktemp("py") / "plan.json"
    calls = []
    p = baustelle.plan(baustelle.generate("wall", **WALL), seed=SEED, out=path,
                       progress=calls.append)
    return p, path, calls


def test_plan_is_the_clis(cli_plan, py_plan):
    p, path, _ = py_plan
    assert p.complete and len(p.order) == 10 and p.file == str(path)
    assert same_plan(path, cli_plan)
    # to_json() is the plan file, byte for byte.
    assert p.to_json() == path.read_text()
    # The numpy trajectories are the file's numbers.
    doc = json.loads(cli_plan.read_text())
    for name in ("crane", "mobile"):
        robot = p.robots[name]
        assert robot.q.shape == (len(doc["trajectory"]["t"]), len(robot.joints))
        np.testing.assert_array_equal(robot.times, doc["trajectory"]["t"])
        np.testing.assert_array_equal(robot.q, doc["trajectory"][name])
        assert robot.joints == doc["robots"][name]["joints"]
    assert p.order == [x["part"] for x in doc["placements"]]
    assert [g.part for g in p.grasps] == [g["part"] for g in doc["grasps"]]
    assert p.statistics.parts_placed == 10


def test_progress_is_called(py_plan):
    _, _, calls = py_plan
    assert calls and all(isinstance(c, baustelle.Progress) for c in calls)
    assert calls[-1].placed == calls[-1].total == 10
    assert "placed" in calls[0].message


def test_verify_and_export(py_plan, tmp_path):
    p, _, _ = py_plan
    report = baustelle.verify(p, no_stability=True)
    assert report.ok and report.parts_placed == 10
    with pytest.raises(baustelle.InputError, match="the Plan holds its design"):
        p.verify(design="other.json")
    p.export_frames(tmp_path / "frames.json", stride=5)
    assert json.loads(tmp_path.joinpath("frames.json").read_text())["format"] == "baustelle-frames"
    # Compact by default (a shape's pose only where it moved); all_poses, stride=1: every one.
    p.export_frames(tmp_path / "compact.json")
    p.export_frames(tmp_path / "full.json", stride=1, all_poses=True)
    compact, full = (json.loads(tmp_path.joinpath(f).read_text())
                     for f in ("compact.json", "full.json"))
    assert len(full["samples"]) == len(p.robots["crane"].times) > len(compact["samples"])
    assert None in compact["samples"][1]["poses"]
    assert all(pose is not None for s in full["samples"] for pose in s["poses"])
    p.export_compas(tmp_path / "plan.compas.json")
    doc = json.loads(tmp_path.joinpath("plan.compas.json").read_text())
    assert doc["dtype"] == "compas_assembly.datastructures/Assembly"
    nodes = doc["data"]["graph"]["data"]["node"]
    assert sorted(node["order"] for node in nodes.values()) == list(range(10))
    trajectories = doc["data"]["attributes"]["trajectories"]
    assert {t["dtype"] for t in trajectories} == {"compas_fab.robots/JointTrajectory"}
    assert trajectories[0]["data"]["joint_names"] == list(p.robots["crane"].joints)


def interrupted_plan(**options):
    """A plan stopped by a KeyboardInterrupt from its progress callback after the first commit."""
    def stop(progress):
        if progress.placed > 0:
            raise KeyboardInterrupt
    with pytest.raises(baustelle.PlanInterrupted) as e:
        baustelle.plan(generate="wall", param=WALL, seed=SEED, progress=stop, **options)
    return e.value


def test_interrupt_from_the_callback_resumes_to_the_same_plan(cli_plan, tmp_path):
    e = interrupted_plan()
    assert isinstance(e, KeyboardInterrupt)
    assert e.plan is not None and not e.plan.complete and 0 < len(e.plan.order) < 10
    assert e.out is None and e.plan.file is None  # its temporary file is gone
    resumed = baustelle.plan(resume=e.plan, out=tmp_path / "resumed.json")
    assert resumed.complete
    assert same_plan(tmp_path / "resumed.json", cli_plan)


def test_ctrl_c_leaves_a_resumable_plan_file(cli_plan, tmp_path):
    out = tmp_path / "partial.json"
    first = threading.Event()

    def on_progress(progress):
        if progress.placed > 0:
            first.set()

    # SIGINT from another thread while the planner runs with the GIL released, as Ctrl-C.
    killer = threading.Thread(target=lambda: first.wait(60) and os.kill(os.getpid(), signal.SIGINT))
    killer.start()
    with pytest.raises(baustelle.PlanInterrupted) as e:
        baustelle.plan(generate="wall", param=WALL, seed=SEED, out=out, progress=on_progress)
    killer.join()
    assert e.value.out == out and out.exists()
    assert not json.loads(out.read_text())["complete"]
    # The CLI resumes it, as a killed run's file.
    r = cli("-q", "plan", "--resume", str(out))
    assert r.returncode == 0, r.stderr
    assert same_plan(out, cli_plan)


def test_another_exception_from_the_callback_propagates():
    def fail(progress):
        raise ValueError("stop here")
    with pytest.raises(ValueError, match="stop here"):
        baustelle.plan(generate="wall", param=WALL, seed=SEED, progress=fail)


def error_of(*args):
    r = cli(*args)
    assert r.returncode == 2, r.stderr
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith("error: ")
    return line[len("error: "):]


def test_a_bad_design_raises_the_clis_message(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "baustelle-design", "version": 1, "parts": [}')
    with pytest.raises(baustelle.InputError) as e:
        baustelle.load(bad)
    assert str(e.value) == error_of("inspect", str(bad))
    assert e.value.file == str(bad)
    with pytest.raises(baustelle.InputError) as e:
        baustelle.plan(bad, out=tmp_path / "x.json")
    assert str(e.value) == error_of("plan", "--design", str(bad), "--out", str(tmp_path / "x.json"))


def test_bad_options_raise_the_clis_messages(tmp_path):
    design = baustelle.generate("wall", **WALL)
    out = str(tmp_path / "x.json")
    for kwargs, flags in [({"n_max": 0}, ["--n-max", "0"]), ({"epsilon": float("nan")}, ["--epsilon", "nan"]),
                          ({"psi": "sideways"}, ["--psi", "sideways"]), ({"seed": -1}, ["--seed", "-1"])]:
        with pytest.raises(baustelle.InputError) as e:
            baustelle.plan(design, out=out, **kwargs)
        assert str(e.value) == error_of("plan", *WALL_FLAGS, *flags, "--out", out)
    with pytest.raises(baustelle.InputError) as e:
        baustelle.generate("wall", bricks=0.5)
    assert str(e.value) == error_of("generate", "wall", "--param", "bricks=0.5")
    with pytest.raises(TypeError, match="nmax"):
        baustelle.plan(design, nmax=2)


def test_designs_from_files_and_dicts():
    path = ROOT / "tests" / "data" / "designs" / "two_boxes_compas.json"
    from_file = baustelle.load(path)
    from_dict = baustelle.load(json.loads(path.read_text()))
    assert from_file.ids == from_dict.ids and len(from_file) == 2
    np.testing.assert_array_equal(from_file.positions, from_dict.positions)
    assert from_file.file == str(path) and from_dict.file is None
    stats = baustelle.inspect(path)
    assert stats["parts"] == 2 and "planarity" in stats
    assert baustelle.inspect(from_dict)["parts"] == 2
    report = baustelle.stability(from_file, placed=from_file.ids)
    assert report["format"] == "baustelle-stability" and report["stands"]


def test_stubs_name_every_plan_flag():
    """__init__.pyi's plan() keywords are the flags of `baustelle plan`, no more, no fewer."""
    stub = ast.parse((pathlib.Path(baustelle.__file__).parent / "__init__.pyi").read_text())
    plan = next(f for f in stub.body if isinstance(f, ast.FunctionDef) and f.name == "plan")
    keywords = {a.arg for a in plan.args.kwonlyargs} - {"progress"}
    flags = {name.replace("-", "_") for name, _ in baustelle._core._plan_flags()}
    assert keywords == flags - {"design"}
