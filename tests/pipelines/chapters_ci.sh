#!/usr/bin/env bash
# make test-chapters: `make all-chapters SCALE=ci` from scratch in a scratch
# OUT_ROOT (-j2, one thread per tool), then every report rendered in
# headless Chromium (Debian package chromium, installed when missing): the
# page must load every figure it shows (the report's own load check,
# #image-check, reads img.complete and naturalWidth), and each report must
# draw at least the figures of the tools in this tree (the triaxial tests).
# Prints the wall time of the chapters.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-chapters.XXXXXX")
[ "${KEEP_OUT:-0}" = 1 ] || trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

start=$(date +%s)
make --no-print-directory all-chapters SCALE=ci OUT_ROOT="$out" THREADS=1 -j"${JOBS:-2}" > "$out/log" 2>&1 \
  || { tail -40 "$out/log"; fail "make all-chapters SCALE=ci failed"; }
echo "all-chapters SCALE=ci: $(( $(date +%s) - start )) s wall (-j${JOBS:-2}, THREADS=1)"
grep -E 'skipped|report.html:' "$out/log" || true

if ! command -v chromium >/dev/null; then
  echo "installing Debian package chromium"
  SUDO=$([ "$(id -u)" = 0 ] || echo sudo)
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium
fi
for ch in 3 4 5; do
  rep="$out/chapter$ch/ci/report.html"
  [ -f "$rep" ] || fail "no $rep"
  nimg=$(grep -o "<img " "$rep" | wc -l)
  [ "$nimg" -ge 1 ] || fail "chapter $ch: no figure in the report"
  dom=$(timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
        --user-data-dir="$out/chromium" --allow-file-access-from-files --virtual-time-budget=10000 \
        --dump-dom "file://$rep" 2>/dev/null) || fail "chapter $ch: chromium failed"
  line=$(grep -o "<p id=\"image-check\"[^>]*>[^<]*" <<<"$dom" || true)
  loaded=$(sed -n 's/.*data-loaded="\([0-9]*\)".*/\1/p' <<<"$line")
  failed=$(sed -n 's/.*data-failed="\([0-9]*\)".*/\1/p' <<<"$line")
  [ -n "$loaded" ] || fail "chapter $ch: the page's load check did not run: $line"
  [ "$failed" = 0 ] && [ "$loaded" = "$nimg" ] || fail "chapter $ch: ${line#*>}"
  echo "chapter $ch: ${line#*>}"
done
echo "test-chapters: passed"
