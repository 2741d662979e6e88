#!/usr/bin/env bash
# Every CLI option that the program's own text names (the string literals of src/, error messages
# and hints among them: "--hull loads it so") is an option some subcommand accepts: it appears in
# `baustelle --help` or `baustelle SUBCOMMAND --help`. A message naming a flag that does not
# exist (it once said --hull-nonconvex for --hull) fails here with the file and line.
source "$(dirname "$0")/common.bash"

# The --flags in string literals of src/ outside the unit tests, as "FLAG FILE:LINE". Comments,
# character literals and raw strings are skipped or read as C++ does; adjacent literals are joined
# first, so a flag split over two of them is still found.
flags=$(
  python3 - "$SRC/src" <<'EOF'
import pathlib, re, sys

def literals(text):
    """(line, contents) of each run of adjacent string literals in C++ source text."""
    out, i, n, line = [], 0, len(text), 1
    run, run_line, joinable = None, 0, False
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            line += text.count("\n", i, j)
            i = j
            continue
        raw = re.match(r'(?:u8|u|U|L)?R"([^(\s]*)\(', text[i:i + 20])
        if raw or c == '"':
            if raw:
                end = text.find(")" + raw.group(1) + '"', i)
                end = n if end < 0 else end
                body = text[i + raw.end():end]
                j = end + len(raw.group(1)) + 2
            else:
                j, body = i + 1, []
                while j < n and text[j] != '"':
                    if text[j] == "\\":
                        body.append(text[j:j + 2])
                        j += 2
                    else:
                        body.append(text[j])
                        j += 1
                body, j = "".join(body), j + 1
            if run is not None and joinable:
                run += body
            else:
                if run is not None:
                    out.append((run_line, run))
                run, run_line = body, line
            joinable = True
            line += text.count("\n", i, j)
            i = j
            continue
        if c == "'":
            j = i + 1
            while j < n and text[j] != "'":
                j += 2 if text[j] == "\\" else 1
            i = j + 1
            joinable = False
            continue
        if c == "\n":
            line += 1
        if not c.isspace():
            joinable = False
        i += 1
    if run is not None:
        out.append((run_line, run))
    return out

root = pathlib.Path(sys.argv[1])
for path in sorted(root.rglob("*")):
    if path.suffix not in (".cpp", ".hpp") or "test" in path.relative_to(root).parts:
        continue
    for line, text in literals(path.read_text(encoding="utf-8")):
        for flag in re.findall(r"(?<![\w-])--[a-z][a-z0-9]*(?:-[a-z0-9]+)*", text):
            print(flag, f"{path.relative_to(root.parent)}:{line}")
EOF
) || fail "could not read the string literals of $SRC/src"
[[ -n "$flags" ]] || fail "found no --flag in the string literals of $SRC/src"

# What the CLI accepts: the options every --help lists.
help=$("$BIN" --help 2>&1)
subcommands() { awk 'toupper($0) ~ /^SUBCOMMANDS:/ {on = 1; next} on && /^  [a-z]/ {print $1}'; }
for sub in $("$BIN" --help 2>&1 | subcommands); do
  help+=$'\n'$("$BIN" "$sub" --help 2>&1)
  # and theirs (sweep collect)
  for nested in $("$BIN" "$sub" --help 2>&1 | subcommands); do
    help+=$'\n'$("$BIN" "$sub" "$nested" --help 2>&1)
  done
done
grep -q -- "--json" <<<"$help" || fail "the --help texts list no options: $help"

# The flags of the programs the sweep's runners start (GNU parallel, sbatch), in the file that
# builds their command lines and the job script: not Baustelle's.
foreign="--will-cite --joblog --arg-file --job-name --array --output --cpus-per-task --parsable"
checked=0
while read -r flag where; do
  [[ -n "$flag" ]] || continue
  [[ $where == src/cli/sweep_command.cpp:* && " $foreign " == *" $flag "* ]] && continue
  checked=$((checked + 1))
  grep -Eq -- "(^|[^a-z0-9-])${flag}([^a-z0-9-]|$)" <<<"$help" ||
    fail "$where names $flag, which no subcommand accepts (see baustelle SUBCOMMAND --help)"
done <<<"$flags"
((checked > 50)) || fail "only $checked flags found in the string literals: is the scan broken?"
finish
