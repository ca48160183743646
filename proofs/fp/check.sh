#!/usr/bin/env bash
# Re-checks every floating-point claim of proofs/fp/README.md: runs each Sollya script (which
# prints PASS or FAIL per claim and END when it finished), each Gappa script (which fails
# unless its goal is proved), checks that the constants the scripts use are the ones in the
# Rust sources and in the other scripts, and that src/kernels/exp_table.rs is the table that
# exp_table.sollya generates. Exits non-zero on the first failure.
#
# Needs bash, coreutils, grep, sed, awk, diff, and Debian's `gappa` and `sollya` packages
# (`apt-get install gappa sollya`; Gappa 1.4.1 and Sollya 8.0 on Debian 12). Runs from any
# directory: `proofs/fp/check.sh`.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$here"
for tool in gappa sollya; do
  command -v "$tool" >/dev/null || { echo "check.sh: $tool not found (apt-get install gappa sollya)" >&2; exit 2; }
done

fail() { echo "FAIL: $*" >&2; exit 1; }
now() { date +%s.%N; }
since() { awk -v a="$(now)" -v b="$1" 'BEGIN { printf "%.2f", a - b }'; }
start=$(now)
claims=0
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# A literal that a script says another file must contain (Rust files compared without the
# digit separators `_`).
require_literal() {
  local file=$1 literal=$2 text
  [ -f "$file" ] || fail "$file (named by a SHARED line) does not exist"
  text=$(tr -d '_' < "$file")
  grep -qF -- "$literal" <<<"$text" || fail "$file does not contain the literal $literal"
}

# --- Sollya: the approximation errors, the constants, the ulp conversions -----------------
for script in exp.sollya tanh_rational.sollya ulps.sollya sincos.sollya; do
  t0=$(now)
  out=$(sollya --warnonstderr "$script" 2>"$scratch/err") || fail "$script: sollya exited with $?"
  if [ -s "$scratch/err" ]; then cat "$scratch/err" >&2; fail "$script: sollya warned (above)"; fi
  grep -q '^END$' <<<"$out" || { echo "$out" >&2; fail "$script did not run to its end"; }
  if grep -q '^FAIL' <<<"$out"; then grep '^FAIL' <<<"$out" >&2; fail "$script: a claim does not hold"; fi
  n=$(grep -c '^PASS' <<<"$out")
  claims=$((claims + n))
  while read -r _ file literal; do
    require_literal "$file" "$literal"
  done < <(grep '^SHARED' <<<"$out")
  printf '%-24s %3d claims, %3d shared literals  %6ss\n' "$script" "$n" \
    "$(grep -c '^SHARED' <<<"$out")" "$(since "$t0")"
done

# --- The table of exp --------------------------------------------------------------------
./gen_exp_table.sh > "$scratch/exp_table.rs"
diff -u ../../src/kernels/exp_table.rs "$scratch/exp_table.rs" >&2 \
  || fail "src/kernels/exp_table.rs differs from gen_exp_table.sh's output"
echo "exp_table.rs             is exp_table.sollya's table"

# --- The five rational-branch scripts differ only in their range, bound and split ---------
strip_case() { grep -v -e '^# Range ' -e '^# split; check.sh' -e '^# |z - Y| <= ' -e '^{ a in ' \
  -e '^  -> |(z - Y)' -e '^\$ a in ' -e '^         [0-9]' "$1"; }
strip_case tanh_rational_1.g > "$scratch/r1"
for i in 2 3 4 5; do
  strip_case "tanh_rational_$i.g" | diff -u "$scratch/r1" - >&2 \
    || fail "tanh_rational_$i.g differs from tanh_rational_1.g outside its range"
done
echo "tanh_rational_[1-5].g    share one model"

# --- The exponential branch is one model in two scripts (k = 1 ... 6, and k >= 7) ---------
strip_goal() { sed -e '/^#/d' -e '/^  \/\\ I in \[1b-/,/}$/d' "$1"; }
strip_goal tanh_exp.g | diff -u - <(strip_goal tanh_exp_tail.g) >&2 \
  || fail "tanh_exp_tail.g differs from tanh_exp.g outside its goal"
echo "tanh_exp[_tail].g        share one model"

# --- Gappa: the rounding of each evaluation -----------------------------------------------
for script in exp_reduction.g exp_eval.g tanh_rational_1.g tanh_rational_2.g \
  tanh_rational_3.g tanh_rational_4.g tanh_rational_5.g tanh_exp.g tanh_exp_tail.g window.g \
  monitor.g stable_tanh_libm.g sincos_reduction.g sin_eval.g cos_eval.g; do
  t0=$(now)
  if ! gappa -Eprecision=100 "$script" >"$scratch/out" 2>&1; then
    grep -v -e 'assumed to be nonzero' -e 'maximum number of iterations' "$scratch/out" >&2 || true
    fail "$script: Gappa did not prove the goal"
  fi
  # A rewriting hint that is not an identity would make the proof meaningless.
  if grep -q 'not trivially equal' "$scratch/out"; then
    grep -A1 'not trivially equal' "$scratch/out" >&2
    fail "$script: a hint is not an identity"
  fi
  claims=$((claims + 1))
  printf '%-24s proved                          %6ss\n' "$script" "$(since "$t0")"
done

# Every script held: one libtest-like line each, which `ava obligations` reads from the log
# (`.ci/run` appends this output to target/ava-test.log).
echo "     Running proofs/fp/check.sh"
for script in *.g; do
  echo "test proofs/fp/$script ... ok"
done
echo "all $claims claims certified in $(since "$start") s"
