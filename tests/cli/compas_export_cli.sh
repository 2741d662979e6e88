#!/usr/bin/env bash
# `baustelle export PLAN --compas OUT.json` on a real plan (a three-brick wall made by `baustelle
# plan`, committed in src/plan/test/data): the file reads back as a design with our COMPAS
# importer (inspect), Python's json.load reads it and every envelope carries a COMPAS dtype with
# its data (what compas.json_load decodes; compas itself is not installable here: Debian has no
# python3-compas), graph keys are Python literals (compas 1.x reads them with literal_eval), and
# bad input is a one-line error with exit code 2.
source "$(dirname "$0")/common.bash"

cp "$SRC/src/plan/test/data/wall-b2ff14f.plan.json" "$TMP/plan.json"
P=$TMP/plan.json

expect_exit 0 "compas.json: COMPAS assembly of 3 blocks, 24 joint trajectories written" -- \
  "$BIN" export "$P" --compas "$TMP/compas.json"
expect_exit 0 "parts +3" -- "$BIN" inspect "$TMP/compas.json"
# Both outputs at once.
expect_exit 0 "frames of 241 samples .*written" -- \
  "$BIN" export "$P" --compas "$TMP/both.json" --frames "$TMP/frames.json"
cmp -s "$TMP/compas.json" "$TMP/both.json" || fail "the export is not reproducible"

jq -e '.dtype == "compas_assembly.datastructures/Assembly" and
       .data.graph.dtype == "compas.datastructures/Graph" and
       ([.data.graph.data.node[].order] | sort) == [0, 1, 2] and
       .data.graph.data.node["0"].part == "P000" and
       (.data.attributes.trajectories | length) == 24' "$TMP/compas.json" >/dev/null ||
  fail "COMPAS document: $(head -c 400 "$TMP/compas.json")"

if command -v python3 >/dev/null; then
  python3 - "$TMP/compas.json" "$P" <<'EOF' || fail "python3 json.load check"
import ast, json, re, sys

doc = json.load(open(sys.argv[1]))
plan = json.load(open(sys.argv[2]))
KNOWN = {"compas_assembly.datastructures/Assembly", "compas.datastructures/Graph",
         "compas_assembly.datastructures/Block", "compas_fab.robots/JointTrajectory",
         "compas_assembly.datastructures/Interface", "compas.geometry/Frame"}
GUID = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}$")

def walk(o, seen):
    """What compas's DataDecoder does: every object with a dtype is an envelope of data."""
    if isinstance(o, dict):
        if "dtype" in o:
            assert o["dtype"] in KNOWN, o["dtype"]
            assert "data" in o, o["dtype"]
            assert "guid" not in o or GUID.match(o["guid"]), o["guid"]
            seen.add(o["dtype"])
        for v in o.values():
            walk(v, seen)
    elif isinstance(o, list):
        for v in o:
            walk(v, seen)

seen = set()
walk(doc, seen)
assert seen == KNOWN, seen
graph = doc["data"]["graph"]["data"]
for table in ("node", "edge", "adjacency"):
    for key in graph[table]:
        assert isinstance(ast.literal_eval(key), int), key
# Every pair of touching parts carries its contact polygons as compas_assembly Interfaces.
faces = 0
for u, row in graph["edge"].items():
    for v, attributes in row.items():
        for face in attributes.get("interfaces", []):
            data = face["data"]
            assert len(data["points"]) >= 3 and data["size"] > 0, (u, v)
            faces += 1
assert faces > 0, "no interfaces in the edges"
trajectories = doc["data"]["attributes"]["trajectories"]
joints = {r: plan["robots"][r]["joints"] for r in ("crane", "mobile")}
times = plan["trajectory"]["t"]
for trajectory in trajectories:
    data = trajectory["data"]
    for key in ("points", "joint_names", "start_configuration", "fraction",
                "attached_collision_meshes", "planning_time", "attributes"):
        assert key in data, key
    robot = data["attributes"]["robot"]
    assert data["joint_names"] == joints[robot]
    t0 = data["attributes"]["t_begin"]
    start = times.index(t0)
    last = -1.0
    for j, point in enumerate(data["points"]):
        d = point["time_from_start"]
        t = d["secs"] + 1e-9 * d["nsecs"]
        assert t >= last and abs(t0 + t - times[start + j]) <= 1e-9, (t, times[start + j])
        last = t
        assert point["joint_values"] == plan["trajectory"][robot][start + j]
        assert len(point["joint_types"]) == len(point["joint_values"])
    assert data["attributes"]["t_end"] == times[start + len(data["points"]) - 1]
EOF
fi

# Designs read from COMPAS (compas_cra's cubes, and concave-long's two interlocking non-convex
# blocks, of which the planner places one): planned in about a second each, exported, their
# blocks keep the file's keys and vertices (the non-convex ones as their closed mesh, face for
# face), and a block the plan does not place has no order.
for sample in cubes concave-long; do
  cp "$SRC/tests/data/compas/$sample.json" "$TMP/$sample.json"
  # Exit code 1 when not every block is placed; the plan is written either way.
  (cd "$TMP" && "$BIN" plan --design "$sample.json" --out "$sample.plan.json" --no-progress \
    >"$sample.log" 2>&1)
  [[ -s $TMP/$sample.plan.json ]] || fail "plan $sample: $(tail -3 "$TMP/$sample.log")"
  expect_exit 0 "written" -- "$BIN" export "$TMP/$sample.plan.json" --design "$TMP/$sample.json" \
    --compas "$TMP/$sample.compas.json"
  command -v python3 >/dev/null || continue
  python3 - "$TMP/$sample.json" "$TMP/$sample.compas.json" "$TMP/$sample.plan.json" <<'PY' ||
import json, sys

original, exported, plan = (json.load(open(f)) for f in sys.argv[1:])
nodes = exported["data"]["graph"]["data"]["node"]
source = original["data"]["graph"]["data"]["node"]
assert sorted(nodes) == sorted(source), (sorted(nodes), sorted(source))
placed = [p["part"] for p in plan["placements"]]
for key, node in nodes.items():
    a = [(v["x"], v["y"], v["z"]) for v in source[key]["block"]["data"]["vertex"].values()]
    b = [(v["x"], v["y"], v["z"]) for v in node["block"]["data"]["vertex"].values()]
    near = lambda p, q: min(max(abs(x - y) for x, y in zip(p, r)) for r in q)
    assert max(max(near(p, b) for p in a), max(near(p, a) for p in b)) <= 1e-9, key
    assert len(node["block"]["data"]["face"]) == len(source[key]["block"]["data"]["face"]), key
    assert node["part"] == key
    assert node["order"] == (placed.index(key) if key in placed else None), key
PY
    fail "$sample: the export does not keep the file's blocks"
done

# Bad input: one line naming the file (or the option) and the problem, exit code 2.
expect_exit 2 "give --frames FILE, --compas FILE or both" -- "$BIN" export "$P"
expect_exit 2 "--stride, --only-moving and --all-poses shape the frames" -- \
  "$BIN" export "$P" --compas "$TMP/x.json" --stride 5
expect_exit 2 "missing.json: cannot read" -- "$BIN" export "$TMP/missing.json" --compas "$TMP/x.json"
echo '{"format": "baustelle-plan", "version": 1,' >"$TMP/broken.json"
expect_exit 2 "broken.json: line 1, column [0-9]+: invalid JSON" -- \
  "$BIN" export "$TMP/broken.json" --compas "$TMP/x.json"
jq 'del(.trajectory.t)' "$P" >"$TMP/no_t.json"
expect_exit 2 "no_t.json: /trajectory: missing key \"t\"" -- \
  "$BIN" export "$TMP/no_t.json" --compas "$TMP/x.json"
"$BIN" generate wall --param bricks=2 --param courses=1 --out "$TMP/other.json" >/dev/null ||
  fail "generate wall"
expect_exit 2 "plan.json: /design/hash" -- "$BIN" export "$P" --design "$TMP/other.json" --compas "$TMP/x.json"
jq '.trajectory.t[50] = .trajectory.t[48]' "$P" >"$TMP/back.json"
expect_exit 2 "back.json: /trajectory/t/50: .* s is before the sample before it" -- \
  "$BIN" export "$TMP/back.json" --compas "$TMP/x.json" --frames "$TMP/y.json"
[[ -e $TMP/y.json ]] && fail "a plan the COMPAS export refuses left its frames written"
expect_exit 2 "cannot write" -- "$BIN" export "$P" --compas "$TMP/no/such/folder/x.json"
expect_exit 2 "cannot write" -- "$BIN" export "$P" --compas "$TMP"
[[ -e $TMP/x.json ]] && fail "a refused export wrote its output"
[[ $(wc -l <"$TMP/compas.json") -eq 1 ]] || fail "the export is not one line of JSON"

finish
