#!/usr/bin/env bash
# The packages' metadata: desktop-file-validate with nothing to say (not even hints), AppStream
# valid, and one man page per command of `relume --help`, each that man renders without warnings.
#   tests/packaging_check.sh SOURCE_DIR BUILD_DIR RELUME
set -uo pipefail
src=$1 build=$2 relume=$3
status=0
out=$(desktop-file-validate "$src/packaging/org.relume.Relume.desktop" 2>&1)
if [ -n "$out" ]; then echo "desktop-file-validate: $out"; status=1; fi
if ! appstreamcli validate --no-net "$src/packaging/org.relume.Relume.metainfo.xml"; then status=1; fi
if grep -q "inode/directory" "$src/packaging/org.relume.Relume.desktop"; then
  echo "the desktop entry registers Relume for every folder (inode/directory)"; status=1
fi
for c in $("$relume" --help | awk '/^Subcommands:/ {on=1; next} on && /^  [a-z]/ {print $1}'); do
  page="$build/man/relume-$c.1.gz"
  if [ ! -f "$page" ]; then echo "no man page for relume $c ($page)"; status=1; continue; fi
  warnings=$(LC_ALL=C.UTF-8 MANWIDTH=80 man --warnings -l "$page" 2>&1 >/dev/null)
  if [ -n "$warnings" ]; then echo "man relume-$c: $warnings"; status=1; fi
  if ! zcat "$page" | grep -q "^\.TH RELUME-$(echo "$c" | tr a-z A-Z) "; then echo "relume-$c.1: wrong title"; status=1; fi
done
for page in relume relume-studio; do
  [ -f "$build/man/$page.1.gz" ] || { echo "no man page $page.1.gz"; status=1; }
done
exit $status
