#!/usr/bin/env bash
# Golden outputs: a small job per method (direct, 2pp, dpp, orthogonal planes) whose output files'
# checksums are pinned in expected.txt, so that any change in the bytes a printer receives is a
# visible decision. Compares and prints every file that changed; with --bless, writes the new
# checksums into expected.txt after printing what changed (commit it with the reason).
#
# usage: tests/golden/check.sh HOGEL_BINARY [--bless]
set -euo pipefail
trap 'echo "golden outputs: a command failed at line $LINENO" >&2' ERR
hogel=${1:?usage: check.sh HOGEL_BINARY [--bless]}
bless=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/hogel-golden-XXXXXX")
trap 'rm -rf "$work"' EXIT

actual="$work/actual.txt"
: > "$actual"
for job in direct 2pp dpp orthogonal; do
  "$hogel" run --quiet --threads 2 --out "$work/$job" "$here/$job.toml"
  # "JOB PATH XXH3" for every printer file, in the manifest's order.
  python3 - "$work/$job/manifest.json" "$job" >> "$actual" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
for f in m["files"]:
    print(sys.argv[2], f["path"], f["xxh3"])
PY
done

if diff -u "$here/expected.txt" "$actual" > "$work/diff.txt"; then
  echo "golden outputs: $(wc -l < "$actual") files of 4 jobs, every checksum as pinned"
  exit 0
fi
changed=$(grep -c '^+[^+]' "$work/diff.txt" || true)
echo "golden outputs: $changed files differ from tests/golden/expected.txt:"
grep '^[-+][^-+]' "$work/diff.txt" | sed 's/^-/  was /; s/^+/  now /'
if [ "$bless" = "--bless" ]; then
  cp "$actual" "$here/expected.txt"
  echo "blessed: tests/golden/expected.txt rewritten; commit it with the reason the bytes changed"
  exit 0
fi
echo "if the change is intended: tests/golden/check.sh $hogel --bless"
exit 1
