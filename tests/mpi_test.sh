#!/usr/bin/env bash
# The MPI runner on one machine: `mpirun -np 2` and `-np 3` (one thread per rank, oversubscribed)
# give the bytes of a single-process run (and 2 ranks those of adaptive DPP's); a rank killed mid-run (SIGKILL) fails the job with the
# finished files kept and no manifest, and `mpirun ... --resume` then completes it identically.
# Usage: mpi_test.sh HOGEL_BINARY. Exits 77 (skipped) without mpirun.
set -euo pipefail
hogel=$1
if ! command -v mpirun > /dev/null; then
  echo "skipped: mpirun not found (Debian: openmpi-bin)"
  exit 77
fi
# CI runs as root; Open MPI refuses that unless told. Open MPI's own allocations are reported as
# leaks by LeakSanitizer at exit (not hogel's; the other tests keep leak detection on).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "mpi test: $*" >&2; exit 1; }

cat > "$work/job.toml" <<JOB
[scene]
builtin = "demo"
[hologram]
hogels = [12, 10]
printer = "tiny"
[method]
name = "direct"
supersample = 6
[output]
dir = "$work/single"
depth = true
JOB
# Every output file and its checksum (not the stats, the job file naming its folder, the cache).
files() { (cd "$1" && find . -type f ! -name stats.json ! -name job.resolved.toml ! -path './cache/*' | sort | xargs md5sum); }
mpi() { mpirun --oversubscribe --bind-to none -np "$@"; }

"$hogel" run --quiet "$work/job.toml"
for ranks in 2 3; do
  mpi "$ranks" "$hogel" run --quiet -j 1 "$work/job.toml" --out "$work/ranks$ranks" || fail "mpirun -np $ranks failed"
  cmp "$work/single/manifest.json" "$work/ranks$ranks/manifest.json" || fail "$ranks ranks: another manifest"
  diff <(files "$work/single") <(files "$work/ranks$ranks") > /dev/null || fail "$ranks ranks: other files"
  n=$(grep -c '"job_hash"' "$work/ranks$ranks/stats.json")
  [ "$n" -eq $((ranks + 1)) ] || fail "$ranks ranks: stats.json should hold the total and $ranks ranks ($n job hashes)"
done

# Adaptive DPP with kept mixed-level leaves: 2 ranks give the single run's bytes and its
# per-hogel sample range.
sed -e 's|name = "direct"|name = "dpp"\nadaptive = { max_level = 5, tolerance = 0.02 }\nkeep_lightfield = true|' \
  -e '/supersample = 6/d' -e "s|$work/single|$work/adaptive1|" "$work/job.toml" > "$work/adaptive.toml"
"$hogel" run --quiet "$work/adaptive.toml"
mpi 2 "$hogel" run --quiet -j 1 "$work/adaptive.toml" --out "$work/adaptive2" || fail "adaptive: mpirun -np 2 failed"
diff <(files "$work/adaptive1") <(files "$work/adaptive2") > /dev/null || fail "adaptive, 2 ranks: other files"
[ -n "$(find "$work/adaptive2/lightfield" -name '*.hls' | head -1)" ] || fail "adaptive: no kept leaves"
for key in adaptive_samples_min adaptive_samples_max adaptive_leaves; do
  a=$(grep -m1 "\"$key\"" "$work/adaptive1/stats.json") b=$(grep -m1 "\"$key\"" "$work/adaptive2/stats.json")
  [ "$a" = "$b" ] || fail "adaptive, 2 ranks: $key $b, a single run $a"
done

# Kill rank 1 once a few hogels are done. No deadline: the wait ends when rank 1 is found or the
# job ends on its own (a slow machine is not a failure; ctest's timeout catches a hang).
out="$work/killed"
mpi 2 "$hogel" run --quiet -j 1 "$work/job.toml" --out "$out" > "$work/killed.log" 2>&1 &
launcher=$!
victim=""
while kill -0 "$launcher" 2> /dev/null; do
  if [ -f "$out/manifest.journal" ] && [ "$(wc -l < "$out/manifest.journal")" -gt 8 ]; then
    for p in $(pgrep -f "hogel run --quiet -j 1" || true); do
      if tr '\0' '\n' < "/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1"; then victim=$p; fi
    done
    [ -n "$victim" ] && break
  fi
  sleep 0.05
done
[ -n "$victim" ] || fail "the job ended before rank 1 was found running (log: $(cat "$work/killed.log"))"
kill -9 "$victim"
if wait "$launcher"; then fail "the job succeeded although rank 1 was killed"; fi
[ ! -f "$out/manifest.json" ] || fail "a killed job wrote a manifest"
[ -f "$out/manifest.journal" ] || fail "a killed job left no journal"
mpi 2 "$hogel" run --quiet -j 1 --resume "$work/job.toml" --out "$out" > "$work/resume.log" 2>&1 || fail "resume failed: $(cat "$work/resume.log")"
cmp "$work/single/manifest.json" "$out/manifest.json" || fail "resumed: another manifest"
diff <(files "$work/single") <(files "$out") > /dev/null || fail "resumed: other files"
resumed=$(grep -o '"hogels_resumed": [0-9]*' "$out/stats.json" | head -1 | grep -o '[0-9]*$')
[ "$resumed" -gt 0 ] || fail "the resumed run kept nothing"
echo "mpi test: 2 and 3 ranks equal one process; rank 1 killed, resumed ($resumed hogels kept) to the same bytes"
