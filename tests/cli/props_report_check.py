#!/usr/bin/env python3
"""Checks a `baustelle report --stability` folder against its plan file and the verifier's JSON
(tests/cli/props_cli.sh): the props in the viewer's data, the props standing at each placement,
props.svg (one point per subgoal, its count computed here from the plan), the summary line, and
each part's verdict (it stands unless the verifier lists its step as unstable).
Usage: props_report_check.py PLAN.json REPORT_DIR VERIFY.json [VERIFY_TEXT]"""
import json
import re
import sys
import xml.etree.ElementTree as ET

plan_path, report, verify_path = sys.argv[1:4]
verify_text = open(sys.argv[4]).read() if len(sys.argv) > 4 else None
plan = json.load(open(plan_path))
verify = json.load(open(verify_path))
js = open(f"{report}/data.js").read()
prefix = "window.BAUSTELLE_REPORT = "
assert js.startswith(prefix) and js.rstrip().endswith(";"), "data.js is not one assignment"
data = json.loads(js[len(prefix):].rstrip().rstrip(";"))
html = open(f"{report}/index.html").read()
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL", what)


props = plan.get("props", [])
keys = ["id", "part", "top", "installed_before", "removed_after", "t_installed", "t_removed"]
check([{k: p[k] for k in keys} for p in data["props"]] == [{k: p[k] for k in keys} for p in props],
      "the viewer's props are the plan's")
check(data["prop_radius"] == plan["options"].get("prop_radius", 0.05), "prop_radius")


def standing(subgoal):
    return [p["id"] for p in props
            if p["installed_before"] <= subgoal and (p["removed_after"] < 0 or p["removed_after"] >= subgoal)]


counts = [(s["index"], len(standing(s["index"]))) for s in plan["subgoals"]]
if props:
    svg = ET.parse(f"{report}/props.svg").getroot()
    points = [(float(c.get("data-x")), float(c.get("data-y")))
              for c in svg.iter("{http://www.w3.org/2000/svg}circle") if c.get("class") == "point"]
    check(points == [(float(x), float(y)) for x, y in counts],
          f"props.svg points {points[:6]}... are the counts per subgoal {counts[:6]}...")
    check('id="fig-props"' in html, "index.html shows props.svg")
    t_end = plan["trajectory"]["t"][-1]
    hours = sum(((p["t_removed"] if p["removed_after"] >= 0 else t_end) - p["t_installed"]) for p in props) / 3600
    most = max(n for _, n in counts)
    line = f"Temporary props: {len(props)} installed, at most {most} at once, {hours:.2f} prop-hours."
    check(line in html, f"index.html has the summary line '{line}'")
    if verify_text is not None:
        m = re.search(r"props: (\d+) installed, at most (\d+) at once, \d+ left standing at the end, ([0-9.]+) prop-hours", verify_text)
        check(m is not None and (int(m[1]), int(m[2]), m[3]) == (len(props), most, f"{hours:.2f}"),
              f"the verifier's props line agrees: {m[0] if m else verify_text}")
else:
    check("Temporary props" not in html, "no props summary without props")

check(verify["stability"]["checked"], "the verifier checked stability")
falls = {u["part"] for u in verify["stability"]["unstable_steps"]}
step_subgoal = {p["part"]: p["subgoal"] for p in plan["placements"]}
placed = [p for p in data["parts"] if p["step"] >= 0]
check(len(placed) == len(plan["placements"]), "every placed part in the viewer's data")
for p in placed:
    check(p["stable"] == (p["id"] not in falls), f"{p['id']}: stands {p['stable']}, verifier: {p['id'] not in falls}")
    check(p["props"] == standing(step_subgoal[p["id"]]), f"{p['id']}: props then {p['props']}")
check(sum(1 for p in placed if p["stable"] is False) == len(falls), "as many falling steps as the verifier's")
print(f"report checks: {len(props)} props, {len(counts)} subgoals, {len(placed)} verdicts, "
      f"{len(falls)} unstable, {len(failures)} failed")
sys.exit(1 if failures else 0)
