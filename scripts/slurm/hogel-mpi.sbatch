#!/usr/bin/env bash
# Render a hogel job as one MPI job over the allocated nodes (Open MPI's mpirun starts one hogel
# rank per task; rank 0 hands out rows to whichever rank asks and writes the manifest at the end).
#
#   sbatch --nodes=4 --ntasks-per-node=1 --cpus-per-task=32 scripts/slurm/hogel-mpi.sbatch JOB OUTDIR
#   sbatch ... scripts/slurm/hogel-mpi.sbatch JOB OUTDIR --resume     # after a failed run
#
# JOB and OUTDIR must be paths every node sees. Environment: HOGEL (the binary, built with MPI),
# HOGEL_THREADS (threads per rank; default SLURM_CPUS_PER_TASK).
#SBATCH --job-name=hogel-mpi
#SBATCH --output=hogel-mpi-%j.log
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --nodes=K $0 JOB OUTDIR [--resume]" >&2
  exit 2
fi
job=$1 out=$2
shift 2
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
[ -n "${SLURM_SUBMIT_DIR:-}" ] && [ -x "$SLURM_SUBMIT_DIR/build/bin/hogel" ] && here="$SLURM_SUBMIT_DIR/scripts/slurm"
hogel=${HOGEL:-$(command -v hogel || echo "$here/../../build/bin/hogel")}
threads=${HOGEL_THREADS:-${SLURM_CPUS_PER_TASK:-0}}
exec mpirun --bind-to none "$hogel" run "$job" --out "$out" -j "$threads" "$@"
