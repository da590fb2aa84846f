#!/usr/bin/env bash
# The graded PSD of chapter 5 (pipelines/scales/psd-chapter5.txt) against
# what thesis 5.2.1 and 5.2.4 state (pipelines/scales/psd_check.py):
#  1. the table meets r_max/r_min = 10, Cu = 1.98, r_min = 0.48 r_mean and
#     the <r^3> of 5,000 spheres at e = 0.55 in a 43.7 r_mean box;
#  2. the check fails on a table that misses one of them: the former
#     former table (<r^3>/r_mean^3 3.55) and the table with d20 moved;
#  3. gen-sample's draw of 5,000 spheres from the table (one step, no
#     expansion) has the table's <r^3>/r_mean^3 within 4 standard errors, and
#     a draw from the former table does not.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-psd.XXXXXX")
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
py=/usr/bin/python3
check=pipelines/scales/psd_check.py
table=pipelines/scales/psd-chapter5.txt

echo "1. $table meets the thesis numbers"
$py $check $table --check || fail "$table does not meet the thesis numbers"

echo "2. tables that miss them fail"
printf '%s\n' '1.0e-4 0.0' '2.0e-4 0.05' '3.0e-4 0.12' '4.0e-4 0.20' '6.0e-4 0.42' '7.92e-4 0.60' '9.0e-4 0.80' \
  '1.0e-3 1.0' > "$out/former.txt"
if $py $check "$out/former.txt" --check 2>"$out/err"; then fail "the former table passed"; fi
grep -q 'r^3' "$out/err" || fail "the former table failed for another reason: $(cat "$out/err")"
sed 's/^2.8115e-04 0.2050$/2.8115e-04 0.2300/' $table > "$out/moved.txt"
cmp -s $table "$out/moved.txt" && fail "the d20 row was not found in $table"
if $py $check "$out/moved.txt" --check 2>"$out/err"; then fail "a table with d20 moved passed"; fi
grep -q 'Cu' "$out/err" || fail "the moved table failed for another reason: $(cat "$out/err")"

echo "3. gen-sample draws the table's moments"
draw() { bin/gen-sample --count 5000 --psd "$1" --stress 20e3 --seed 5 --threads 1 --max-steps 1 --quiet -o "$2" >/dev/null; }
draw $table "$out/drawn.h5"
$py $check $table --check --sample "$out/drawn.h5" || fail "gen-sample's draw differs from the table"
draw "$out/former.txt" "$out/former.h5"
if $py $check $table --check --sample "$out/former.h5" 2>"$out/err"; then
  fail "a draw from the former table passed as one from $table"; fi
echo "test_psd: ok"
