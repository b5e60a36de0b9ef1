#!/usr/bin/env bash
# Golden outputs: a small job per method (direct, 2pp, dpp, orthogonal planes) whose output files'
# checksums are pinned, so that any change in the bytes a printer receives is a visible decision.
# Compares and prints every file that changed; with --bless, writes the new checksums after
# printing what changed (commit them with the reason).
#
# The checksums are pinned per CPU family, expected-VENDOR-ISA.txt (expected-intel-avx512.txt,
# expected-amd-avx2.txt, ...): the same job gives a few other 8-bit codes on an AMD AVX2 machine
# than on an Intel AVX-512 one, most likely because Embree's ray-triangle tests use the CPU's
# approximate reciprocal instructions (rcpps and its AVX-512 form), whose last bits may differ
# between vendors, so a line that grazes an edge can hit on one CPU and miss on another (within
# one machine, output never depends on threads, processes or shards). A family with no file yet is reported and skipped (exit 77); --bless
# creates its file.
#
# usage: tests/golden/check.sh HOGEL_BINARY [--bless]
set -euo pipefail
trap 'echo "golden outputs: a command failed at line $LINENO" >&2' ERR
hogel=${1:?usage: check.sh HOGEL_BINARY [--bless]}
bless=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
# The family: vendor, and the widest ISA Embree 3 uses here (AVX-512 needs F, CD, DQ, BW and VL).
flags=$(grep -m1 '^flags' /proc/cpuinfo || true)
has() { for f in "$@"; do [[ " $flags " == *" $f "* ]] || return 1; done; }
case $(grep -m1 '^vendor_id' /proc/cpuinfo | awk '{print $3}') in
  GenuineIntel) vendor=intel ;;
  AuthenticAMD) vendor=amd ;;
  *) vendor=other ;;
esac
if has avx512f avx512cd avx512dq avx512bw avx512vl; then isa=avx512
elif has avx2; then isa=avx2
else isa=sse; fi
expected="$here/expected-$vendor-$isa.txt"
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

name="tests/golden/$(basename "$expected")"
if [ ! -f "$expected" ]; then
  if [ "$bless" = "--bless" ]; then
    cp "$actual" "$expected"
    echo "blessed: $name created for this CPU family ($vendor, $isa); commit it"
    exit 0
  fi
  echo "golden outputs: no checksums pinned for this CPU family ($vendor, $isa): skipped;" \
       "tests/golden/check.sh $hogel --bless creates $name"
  exit 77
fi
if diff -u "$expected" "$actual" > "$work/diff.txt"; then
  echo "golden outputs: $(wc -l < "$actual") files of 4 jobs, every checksum as pinned ($name)"
  exit 0
fi
changed=$(grep -c '^+[^+]' "$work/diff.txt" || true)
echo "golden outputs: $changed files differ from $name:"
grep '^[-+][^-+]' "$work/diff.txt" | sed 's/^-/  was /; s/^+/  now /'
if [ "$bless" = "--bless" ]; then
  cp "$actual" "$expected"
  echo "blessed: $name rewritten; commit it with the reason the bytes changed (the other" \
       "families' files need the same change, blessed on such a CPU)"
  exit 0
fi
echo "if the change is intended: tests/golden/check.sh $hogel --bless"
exit 1
