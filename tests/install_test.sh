#!/usr/bin/env bash
# `cmake --install` into a temporary prefix, then the installed hogel, moved elsewhere and run from
# another folder, finds the shipped profiles next to itself (PREFIX/share/hogel/printers), takes
# HOGEL_PRINTER_PATH first, and never the source tree's printers/; and imports meshes with the
# installed reader (PREFIX/libexec/hogel/hogel-mesh-reader), saying so in one line when it is gone.
#
# usage: tests/install_test.sh BUILD_DIR
set -euo pipefail
trap 'echo "install test: a command failed at line $LINENO" >&2' ERR
build=${1:?usage: install_test.sh BUILD_DIR}
work=$(mktemp -d "${TMPDIR:-/tmp}/hogel-install-XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "install test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$work/prefix" > /dev/null
mv "$work/prefix" "$work/moved"  # the lookup is relative to the binary, not to the prefix it was built for
prefix="$work/moved"
[ -x "$prefix/bin/hogel" ] || fail "no bin/hogel"
for p in seed-2mm tiny modern-0.5mm; do
  [ -f "$prefix/share/hogel/printers/$p.toml" ] || fail "no share/hogel/printers/$p.toml"
done
[ -x "$prefix/libexec/hogel/hogel-mesh-reader" ] || fail "no libexec/hogel/hogel-mesh-reader"
[ -f "$prefix/share/doc/hogel/README.md" ] || fail "no share/doc/hogel/README.md"

mkdir -p "$work/elsewhere"
cat > "$work/elsewhere/job.toml" <<JOB
[scene]
builtin = "demo"
[hologram]
hogels = [2, 2]
printer = "seed-2mm"
[method]
name = "2pp"
window = [40, 32]
[output]
dir = "out"
JOB
cd "$work/elsewhere"
unset HOGEL_PRINTER_PATH
version=$("$prefix/bin/hogel" --version) || fail "--version"
[[ "$version" == "hogel "* ]] || fail "--version printed '$version'"
"$prefix/bin/hogel" run --quiet --hogels 0,0,1,1 job.toml || fail "run with the installed seed-2mm"
grep -q '"printer": "seed-2mm"' out/shards/0000-0001.0000-0001.stats.json || fail "the shard's stats do not name seed-2mm"
"$prefix/bin/hogel" merge --quiet --allow-missing out || fail "merge with the installed binary"
grep -q '"printer": "seed-2mm"' out/stats.json || fail "stats.json does not name seed-2mm"

# A mesh, read by the installed reader; without it, one message naming where it was looked for.
mesh=/usr/share/assimp/models/PLY/cube.ply
if [ -f "$mesh" ]; then
  sed "s|^builtin = \"demo\"|mesh = \"$mesh\"|" job.toml > mesh.toml
  sed -i 's|^dir = "out"|dir = "mesh-out"|' mesh.toml
  "$prefix/bin/hogel" run --quiet mesh.toml || fail "a mesh job with the installed reader"
  [ -f mesh-out/manifest.json ] || fail "the mesh job wrote no manifest"
  mv "$prefix/libexec/hogel/hogel-mesh-reader" "$work/reader"
  if "$prefix/bin/hogel" check mesh.toml > "$work/noreader.log" 2>&1; then fail "imported a mesh without the reader"; fi
  grep -q "the mesh reader is not installed (looked for $prefix/libexec/hogel/hogel-mesh-reader" "$work/noreader.log" ||
    fail "unexpected message without the reader: $(cat "$work/noreader.log")"
  mv "$work/reader" "$prefix/libexec/hogel/hogel-mesh-reader"
else
  echo "install test: $mesh missing (assimp-testmodels), the mesh import from the prefix not tried"
fi

# HOGEL_PRINTER_PATH comes first.
mkdir -p "$work/mine"
sed 's/^name = "seed-2mm"/name = "my-seed"/' "$prefix/share/hogel/printers/seed-2mm.toml" > "$work/mine/seed-2mm.toml"
# (Output captured first: under pipefail, `grep -q` closing the pipe early could fail the command.)
checked=$(HOGEL_PRINTER_PATH="$work/mine" "$prefix/bin/hogel" check --json job.toml) || fail "check with HOGEL_PRINTER_PATH"
[[ "$checked" == *'"printer": "my-seed"'* ]] || fail "HOGEL_PRINTER_PATH was not looked at first"

# The source tree is not looked at: without the installed tiny.toml, "tiny" is unknown, although
# the source tree (and the build tree's binary) have it.
rm "$prefix/share/hogel/printers/tiny.toml"
sed -i 's/printer = "seed-2mm"/printer = "tiny"/' job.toml
if "$prefix/bin/hogel" check job.toml > "$work/tiny.log" 2>&1; then fail "found tiny outside the prefix"; fi
grep -q "neither a profile file nor a shipped profile" "$work/tiny.log" || fail "unexpected message: $(cat "$work/tiny.log")"
echo "install test: installed to a prefix, moved, ran from elsewhere: profiles found next to the binary, HOGEL_PRINTER_PATH first, the source tree never; meshes read by the installed reader"
