#!/usr/bin/env bash
# Render a hogel job as a Slurm array job, one task per block of whole rows, all into one shared
# output folder; the first task also submits `hogel merge`, which runs once every task has
# succeeded (afterok on the whole array) and writes the folder's manifest.json and stats.json.
#
#   sbatch --array=0-15 [--cpus-per-task=8] scripts/slurm/hogel-array.sbatch JOB OUTDIR
#
# JOB and OUTDIR must be paths every node sees (shared storage). Each task runs
# `hogel run JOB --shard slurm --out OUTDIR`: task I of N renders rows [I*ny/N, (I+1)*ny/N).
# A task that fails can be run again (`sbatch --array=I ...`, it resumes); the merge then waits in
# the queue until it is cancelled (scancel) — run `hogel merge OUTDIR` by hand after the re-run.
# Environment: HOGEL (the binary; default: `hogel` on PATH, else this checkout's build/bin/hogel),
# HOGEL_THREADS (default: the task's CPUs, SLURM_CPUS_PER_TASK, else all cores).
#SBATCH --job-name=hogel
#SBATCH --output=hogel-%A_%a.log
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: sbatch --array=0-N $0 JOB OUTDIR" >&2
  exit 2
fi
job=$1 out=$2
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "hogel-array.sbatch: not an array task: submit with sbatch --array=0-N" >&2
  exit 2
fi
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
# Slurm runs a copy of the script from its spool folder: look for the checkout where it was submitted.
[ -n "${SLURM_SUBMIT_DIR:-}" ] && [ -x "$SLURM_SUBMIT_DIR/build/bin/hogel" ] && here="$SLURM_SUBMIT_DIR/scripts/slurm"
hogel=${HOGEL:-$(command -v hogel || echo "$here/../../build/bin/hogel")}
threads=${HOGEL_THREADS:-${SLURM_CPUS_PER_TASK:-0}}

if [ "$SLURM_ARRAY_TASK_ID" = "${SLURM_ARRAY_TASK_MIN:-0}" ]; then
  sbatch --parsable --job-name=hogel-merge --dependency="afterok:$SLURM_ARRAY_JOB_ID" \
    --output="hogel-merge-%j.log" --wrap "'$hogel' merge '$out'" > /dev/null
fi
exec "$hogel" run "$job" --shard slurm --out "$out" -j "$threads" --quiet
