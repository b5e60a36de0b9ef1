#!/usr/bin/env bash
# Before re-blessing the golden checksums: how far the new bytes are from the old ones. Renders
# the four golden jobs with two hogel binaries (e.g. one built from the previous commit) and prints,
# for every printer file whose pixels differ, oiiotool's RMS error and PSNR, then per job the
# number of files that differ and the lowest PSNR. Needs oiiotool (Debian openimageio-tools).
#
# usage: tests/golden/compare.sh OLD_HOGEL NEW_HOGEL
set -euo pipefail
old=${1:?usage: compare.sh OLD_HOGEL NEW_HOGEL}
new=${2:?usage: compare.sh OLD_HOGEL NEW_HOGEL}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/hogel-golden-compare-XXXXXX")
trap 'rm -rf "$work"' EXIT
for job in direct 2pp dpp orthogonal; do
  "$old" run --quiet --threads 2 --out "$work/old-$job" "$here/$job.toml"
  "$new" run --quiet --threads 2 --out "$work/new-$job" "$here/$job.toml"
  files=0 differ=0 worst=inf
  while read -r rel; do
    files=$((files + 1))
    if cmp -s "$work/old-$job/$rel" "$work/new-$job/$rel"; then continue; fi
    out=$(oiiotool "$work/old-$job/$rel" "$work/new-$job/$rel" --diff 2>&1 || true)
    psnr=$(sed -n 's/.*Peak SNR = \([0-9.infINF]*\).*/\1/p' <<< "$out")
    rms=$(sed -n 's/.*RMS error = \([0-9.e-]*\).*/\1/p' <<< "$out")
    [ -z "$psnr" ] && continue  # bytes differ, pixels equal (metadata only)
    differ=$((differ + 1))
    echo "  $job $rel: RMS $rms, PSNR $psnr dB"
    worst=$(python3 -c "print(min(float('$worst'), float('$psnr')))")
  done < <(python3 -c "import json,sys; [print(f['path']) for f in json.load(open(sys.argv[1]))['files']]" "$work/new-$job/manifest.json")
  echo "$job: $differ of $files files have other pixels; lowest PSNR $worst dB"
done
