#!/usr/bin/env bash
# Builds the report viewer (viewer/: TypeScript + three.js) into OUT_DIR/index.html: the page
# template with the bundled script inlined, the template `baustelle report` fills in.
# Usage: scripts/build-viewer.sh [OUT_DIR]   (default: build/viewer)
# Needs node and npm only here; the packages come from viewer/package-lock.json (npm ci, which
# install-deps.sh has normally run already; offline from npm's cache when possible).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$(realpath -m "${1:-$root/build/viewer}")
viewer=$root/viewer
command -v node >/dev/null || { echo "build-viewer: node is not installed (scripts/install-deps.sh)" >&2; exit 1; }
if [[ ! -x $viewer/node_modules/.bin/esbuild || $viewer/package-lock.json -nt $viewer/node_modules/.package-lock.json ]]; then
  (cd "$viewer" && npm ci --prefer-offline --no-audit --no-fund --loglevel=error)
fi
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$viewer/node_modules/.bin/esbuild" "$viewer/src/main.ts" --bundle --minify --format=iife \
  --target=es2020 --legal-comments=none --log-level=warning --outfile="$tmp/viewer.js"
node - "$viewer/index.html" "$tmp/viewer.js" "$tmp/index.html" <<'JS'
const fs = require("fs");
const [template, js, out] = process.argv.slice(2);
const page = fs.readFileSync(template, "utf8");
// Inside an inline <script>, "</script" would end it early.
const code = fs.readFileSync(js, "utf8").replace(/<\/script/gi, "<\\/script");
if (!page.includes("/*BAUSTELLE_VIEWER_JS*/")) throw new Error("template lacks the script marker");
fs.writeFileSync(out, page.replace("/*BAUSTELLE_VIEWER_JS*/", () => code));
JS
mv "$tmp/index.html" "$out/index.html"
echo "build-viewer: $out/index.html ($(stat -c %s "$out/index.html") bytes)"
