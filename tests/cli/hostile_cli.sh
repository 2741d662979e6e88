#!/usr/bin/env bash
# Issue 18: every subcommand with hostile arguments (NaN, inf, negative, huge and malformed
# numbers; a directory, a device, a FIFO, a missing, empty, binary or deeply nested file as input;
# a directory, a FIFO, a missing folder as output; plans that point outside their folders) exits
# 0, 1 or 2 within a few seconds: never 3 ("internal error"), a signal or a hang. Inputs are tiny
# (a two-brick wall, a one-brick plan), so the whole test takes well under a minute.
source "$(dirname "$0")/common.bash"

LIMIT=${HOSTILE_TIMEOUT:-10}  # s per case: a hang is a failure (loaded CI machines are slow)
cases=0
declare -A outcomes=([0]=0 [1]=0 [2]=0)
slowest=0
slowest_case=""

# hostile ARGS...: one case; fails unless the exit code is 0, 1 or 2 within LIMIT seconds.
hostile() {
  local start end rc ms output
  start=$(date +%s%N)
  output=$(timeout -s KILL "$LIMIT" "$BIN" "$@" 2>&1 </dev/null)
  rc=$?
  end=$(date +%s%N)
  ms=$(((end - start) / 1000000))
  cases=$((cases + 1))
  if ((ms > slowest)); then
    slowest=$ms
    slowest_case="$*"
  fi
  if [[ $rc -eq 0 || $rc -eq 1 || $rc -eq 2 ]]; then
    outcomes[$rc]=$((outcomes[$rc] + 1))
  elif [[ $rc -eq 137 ]]; then
    fail "hang (killed after ${LIMIT} s): baustelle $*"
  else
    fail "exit $rc: baustelle $*: $(head -c 300 <<<"$output")"
  fi
  if grep -q "internal error" <<<"$output"; then fail "internal error: baustelle $*: $output"; fi
}

# Fixtures: a two-brick wall, a one-brick plan of its own, an order, bad files of every kind.
"$BIN" generate wall --param bricks=2 --param courses=1 --out "$TMP/wall.json" >/dev/null ||
  fail "generate wall"
"$BIN" -q plan --generate wall --param bricks=1 --param courses=1 --out "$TMP/plan.json" \
  --no-progress || fail "plan one brick"
D=$TMP/wall.json
P=$TMP/plan.json
echo '["P000", "P001"]' >"$TMP/order.json"
mkdir -p "$TMP/dir"
mkfifo "$TMP/fifo"
: >"$TMP/empty"
head -c 4096 /dev/urandom >"$TMP/binary"
printf '%*s' 100000 '' | tr ' ' '[' >"$TMP/deep.json"
{
  printf '<robot name="r">'
  for ((i = 0; i < 50000; ++i)); do printf '<a>'; done
} >"$TMP/deep.urdf"
{
  printf '(define (domain d) (:requirements :strips) (:predicates (p)) (:action a :parameters () '
  printf ':precondition '
  for ((i = 0; i < 30000; ++i)); do printf '(and '; done
  printf '(p)'
  for ((i = 0; i < 30000; ++i)); do printf ')'; done
  printf ' :effect (p)))'
} >"$TMP/deep.pddl"
printf 'o P\xff\xfe\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n' \
  >"$TMP/latin1.obj"
jq '.parts[0].vertices |= map(map(. * 1e100))' "$D" >"$TMP/huge.json"
inputs=("$TMP/dir" /dev/zero /dev/urandom "$TMP/fifo" "$TMP/missing.json" "$TMP/empty"
  "$TMP/binary" "$TMP/deep.json" "$TMP/deep.urdf" "$TMP/deep.pddl" "$TMP/latin1.obj"
  "$TMP/huge.json" "")
outputs=("$TMP/dir" "$TMP/fifo" "$TMP/no/such/folder/out.json" "")
numbers=(nan -nan NaN inf -inf infinity -1 0 -0 1e-320 1e308 1e999 -1e999 18446744073709551616
  -9223372036854775809 0x10 1,5 "" " 1" "$(printf '9%.0s' {1..400})")

# Numbers: every numeric option of every command.
for v in "${numbers[@]}"; do
  hostile generate wall --seed "$v"
  hostile generate wall --param "bricks=$v"
  for o in --mu --bolt-tension --ground-bolt-tension --lateral; do
    hostile stability "$D" "$o" "$v"
  done
  for o in --planarity-fraction --overlap-fraction; do
    hostile inspect "$D" "$o" "$v"
  done
  for o in --seed --part-scale --t-max-pose --t-max-seq --t-max-full --rrt-resolution \
    --rrt-iterations --t-max-rrt; do
    hostile solve --design "$D" --part P000 --bound pose "$o" "$v"
  done
  for o in --design-seed --seed --n-max --expansions --min-candidates --epsilon --max-candidates \
    --rrt-iterations --rrt-retry-iterations --retry-restarts --rrt-resolution --part-scale --n-t \
    --phase-duration --max-restarts --robot-margin --placing-margin --gripper-margin \
    --part-margin --contact-tolerance --insertion-distance --insertion-slices --min-insertion-up \
    --min-insertion-angle --max-insertion-distance; do
    hostile -q plan --generate wall --param bricks=1 --param courses=1 --out "$TMP/p.json" \
      --no-progress "$o" "$v"
  done
  for o in --mu --bolt-tension --ground-bolt-tension --position-tolerance --angle-tolerance \
    --touch-tolerance --penetration-tolerance --max-step --max-angle-step --max-messages \
    --contact-tolerance --robustness --robustness-seed; do
    hostile verify "$P" "$o" "$v"
  done
  hostile verify "$P" --robustness 1 --robustness-error "$v" 0.2
  hostile verify "$P" --robustness 1 --robustness-error 5 "$v"
  hostile export "$P" --frames "$TMP/frames.json" --stride "$v"
  hostile report "$P" --out "$TMP/report" --stride "$v"
  hostile -q plan --resume "$P" --out "$TMP/p.json" --no-progress --seed "$v"
  hostile -q plan --resume "$P" --out "$TMP/p.json" --no-progress --robot-margin "$v"
done
hostile verify "$P" --robustness-error 5
hostile verify "$P" --robustness-error 5 0.2 7
hostile verify "$P" --robustness 2 --robustness-error 100 10

# Files: every input and output of every command.
for f in "${inputs[@]}"; do
  hostile inspect "$f"
  hostile inspect "$f" --json --hull
  hostile picture "$f" --out "$TMP/pic.svg"
  hostile picture "$D" --plan "$f" --out "$TMP/pic.svg"
  hostile stability "$f"
  hostile stability "$D" --order "$f"
  hostile solve --design "$f" --part P000 --bound pose
  hostile solve --design "$D" --part P000 --bound pose --crane-urdf "$f"
  hostile solve --design "$D" --part P000 --bound pose --mobile-urdf "$f"
  hostile -q plan --design "$f" --out "$TMP/p.json" --no-progress
  hostile -q plan --generate wall --param bricks=1 --param courses=1 --out "$TMP/p.json" \
    --no-progress --domain "$f"
  hostile -q plan --generate wall --param bricks=1 --param courses=1 --out "$TMP/p.json" \
    --no-progress --crane "$f"
  hostile -q plan --resume "$f" --out "$TMP/p.json" --no-progress
  hostile -q plan --resume "$P" --out "$TMP/p.json" --no-progress --domain "$f"
  hostile verify "$f"
  hostile verify "$P" --design "$f"
  hostile export "$f" --frames "$TMP/frames.json"
  hostile export "$f" --compas "$TMP/compas.json"
  hostile report "$f" --out "$TMP/report"
  hostile report "$P" --frames "$f" --out "$TMP/report"
  hostile report "$P" --design "$f" --out "$TMP/report"
done
for f in "${outputs[@]}"; do
  hostile generate wall --out "$f"
  hostile picture "$D" --out "$f"
  hostile solve --design "$D" --part P000 --bound pose --out "$f"
  hostile -q plan --generate wall --param bricks=1 --param courses=1 --no-progress --out "$f"
  hostile verify "$P" --json "$f"
  hostile export "$P" --frames "$f"
  hostile export "$P" --compas "$f"
  hostile report "$P" --out "$f"
done
for f in ../../../../../dev/zero /dev/zero robots/../../../../../../etc/passwd; do
  hostile -q plan --generate wall --param bricks=1 --param courses=1 --out "$TMP/p.json" \
    --no-progress --crane "$f"
done

# Plans that lie: numbers beyond a double, paths out of their folders, wrong types, records of
# parts and robots that do not exist, a plan that does not verify.
bad_plan() {  # NAME JQ-FILTER: a mutation of the one-brick plan
  jq "$2" "$P" >"$TMP/$1.json" || fail "jq $1"
}
bad_plan design_file '.design.file = "../../../../../../dev/zero" | .design.origin = null'
bad_plan crane_urdf '.robots.crane.urdf = "../../../../../../dev/zero"'
bad_plan abs_urdf '.robots.crane.urdf = "/dev/zero"'
bad_plan no_placements '.placements = []'
bad_plan nosuch '.grasps[0].part = "NOSUCH"'
bad_plan tractor '.grasps[0].robot = "tractor"'
bad_plan q_hp '.grasps[0].q_HP = [0, 0, 0, 0]'
bad_plan short_row '.trajectory.crane[1] |= .[1:]'
bad_plan options '.options.n_t = 100000'
bad_plan options_type '.options.n_t = "20"'
bad_plan options_float '.options.n_t = 1e300'
bad_plan domain_hash '.domain.hash = "fnv1a64:0000000000000000"'
bad_plan no_domain 'del(.domain)'
bad_plan jump '.trajectory.crane[1][0] = 1e29'
bad_plan contact '.options.contact_tolerance = 1'
bad_plan contact_type '.options.contact_tolerance = "0.001"'
bad_plan contact_huge '.options.contact_tolerance = 1e300'
bad_plan margin '.options.robot_margin = -1'
bad_plan slices '.options.insertion_slices = 1e9'
bad_plan insertion '.placements[0].insertion = {"direction": [0, 0, 1], "distance": 1e300, "t_begin": 0}'
sed 's/"version":1/"version":1e999/' "$P" >"$TMP/version.json"
for p in "$TMP"/{design_file,crane_urdf,abs_urdf,no_placements,nosuch,tractor,q_hp,short_row,options,options_type,options_float,domain_hash,no_domain,jump,contact,contact_type,contact_huge,margin,slices,insertion,version}.json "$D"; do
  hostile verify "$p"
  hostile verify "$p" --partial --no-stability
  hostile export "$p" --frames "$TMP/frames.json"
  hostile export "$p" --compas "$TMP/compas.json"
  hostile report "$p" --out "$TMP/report"
  hostile picture "$D" --plan "$p" --out "$TMP/pic.svg"
  hostile stability "$D" --order "$p"
  hostile -q plan --resume "$p" --out "$TMP/p.json" --no-progress
done

# sweep: every input as the spec, hostile --jobs, every output as the sweep's folder; collect of
# folders that are no sweep's. (A spec of the tiny wall is never planned: each case is refused.)
for f in "${inputs[@]}"; do
  hostile sweep "$f" --out "$TMP/sweep"
  hostile sweep collect "$f"
done
printf 'generate wall bricks=1 courses=1\nseed: 1\n' >"$TMP/one.spec"
for v in "${numbers[@]}"; do
  [[ $v == 0 || $v == -0 || $v == 1e-320 || $v == " 1" ]] && continue  # would run the sweep
  hostile sweep "$TMP/one.spec" --out "$TMP/sweep" --jobs "$v"
done
for o in "${outputs[@]}"; do
  hostile sweep collect "$TMP/dir" --csv "$o"
done
hostile sweep "$TMP/one.spec" --out "$TMP/sweep" --runner nosuch
# A sweep's folder whose run files (run.json, args.json, started) are every input: status,
# collect and run-one refuse them with a message.
for f in "${inputs[@]}"; do
  [[ -n $f ]] || continue
  for name in run.json args.json started; do
    rm -rf "$TMP/hs"
    mkdir -p "$TMP/hs/runs/0f"
    echo '{"format": "baustelle-sweep-args", "id": "0f", "design": "generate wall", "values": {},
           "argv": [], "cwd": "/"}' >"$TMP/hs/runs/0f/args.json"
    ln -sfn "$f" "$TMP/hs/runs/0f/$name"
    hostile sweep status "$TMP/hs"
    hostile sweep collect "$TMP/hs"
    [[ $name == args.json ]] && hostile sweep run-one "$TMP/hs" 0f
  done
done
hostile sweep status "$TMP/dir"
hostile sweep run-one "$TMP/dir" 00
hostile sweep run-one "$TMP/dir" ../dir
hostile sweep "$TMP/one.spec" --out "$TMP/sweep" --runner slurm --sbatch-args="--a=b
#SBATCH"

# Arguments that are not UTF-8 text (they would end up in JSON outputs), unknown options.
hostile inspect "$TMP/$(printf '\xff').json"
hostile generate wall --out "$TMP/$(printf '\xfe').json"
hostile plan --no-such-option
hostile verify
hostile frobnicate
hostile --version
hostile report --help

echo "hostile: $cases cases: ${outcomes[0]} exit 0, ${outcomes[1]} exit 1, ${outcomes[2]} exit 2;" \
  "slowest $slowest ms ($slowest_case)"
finish
