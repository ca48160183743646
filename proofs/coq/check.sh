#!/usr/bin/env bash
# Checks the Coq proofs of proofs/coq/ (issue 12, section 2):
#   1. no file contains Admitted, admit, Abort, or an axiom of its own (Axiom, Parameter,
#      Conjecture, or a Variable/Hypothesis/Context outside a Section);
#   2. every .v compiles with coqc, in dependency order (coqdep -sort);
#   3. every lemma announced by "(* obligation: ID *)" exists under the name ID with dots and
#      dashes turned into underscores, and Print Assumptions lists only the standard axioms of
#      Coq's reals (and the functional extensionality and excluded middle Coquelicot uses);
#      the output goes to assumptions.txt beside this script;
#   4. prints "test proofs/coq/FILE.v::LEMMA ... ok" for every lemma, under the header
#      "Running proofs/coq/check.sh", when (and only when) all of the above held.
# Needs coqc, coqdep and Coquelicot (Debian: apt-get install coq libcoq-coquelicot).
# Works from any directory; builds in a temporary directory, so nothing is written beside the
# sources but assumptions.txt.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="$here/assumptions.txt"
build="$(mktemp -d)"
trap 'rm -rf "$build"' EXIT

# The axioms a lemma may rest on: the classical reals of Coq's standard library, and what
# Coquelicot's real analysis brings in.
allowed=(
  ClassicalDedekindReals.sig_forall_dec
  ClassicalDedekindReals.sig_not_dec
  FunctionalExtensionality.functional_extensionality_dep
  Classical_Prop.classic
)

fail() { echo "check.sh: $*" >&2; exit 1; }

command -v coqc >/dev/null || fail "coqc not found (apt-get install coq libcoq-coquelicot)"
command -v coqdep >/dev/null || fail "coqdep not found"

cd "$here"
shopt -s nullglob
files=(*.v)
[ "${#files[@]}" -gt 0 ] || fail "no .v files in $here"

# 1. Nothing admitted, nothing assumed. The words are searched in comments too, on purpose:
#    a proof that resisted is reported in README.md, not left in a file.
for f in "${files[@]}"; do
  if grep -nwE 'Admitted|admit|Abort|Axiom|Axioms|Conjecture|Conjectures|Parameter|Parameters' "$f"; then
    fail "$f: Admitted, admit, Abort or an axiom (above)"
  fi
  # Variable/Hypothesis/Context outside a Section are axioms too.
  awk -v file="$f" '
    /^[[:space:]]*Section[[:space:]]/ { depth++ }
    /^[[:space:]]*End[[:space:]]/ { depth-- }
    depth == 0 && /^[[:space:]]*(Local[[:space:]]+)?(Variable|Variables|Hypothesis|Hypotheses|Context)[[:space:]]/ {
      printf "%s:%d: %s\n", file, NR, $0; bad = 1
    }
    END { exit bad }
  ' "$f" || fail "$f: a Variable/Hypothesis/Context outside a Section (above)"
done

# 2. Compile in dependency order.
cp "${files[@]}" "$build/"
cd "$build"
read -r -a order <<<"$(coqdep -sort -Q . AVA "${files[@]}")"
[ "${#order[@]}" -eq "${#files[@]}" ] || fail "coqdep ordered ${#order[@]} of ${#files[@]} files"
for f in "${order[@]}"; do
  echo "coqc $f"
  coqc -q -w -ambiguous-paths -Q . AVA "$f"
done
compiled=$SECONDS

# 3. The obligation lemmas, and what they rest on. Each Print Assumptions walks all of Reals
#    and Coquelicot (about a second), so the lemmas are split over parallel coqc runs.
modules=()
for f in "${order[@]}"; do modules+=("${f%.v}"); done
names=()
for f in "${order[@]}"; do
  # An "(* obligation: ID *)" line, then the next "Lemma NAME" line.
  while IFS=$'\t' read -r id name line; do
    expected="$(printf '%s' "$id" | tr '.-' '__')"
    [ "$name" = "$expected" ] || fail "$f:$line: obligation $id announces lemma $name, expected $expected"
    names+=("$id $f $name")
  done < <(awk '
    match($0, /\(\* obligation: [A-Za-z0-9.-]+ \*\)/) {
      id = substr($0, RSTART + 15, RLENGTH - 18); want = 1; next
    }
    want && match($0, /^[[:space:]]*Lemma[[:space:]]+[A-Za-z0-9_]+/) {
      split(substr($0, RSTART, RLENGTH), w, /[[:space:]]+/)
      name = (w[1] == "Lemma") ? w[2] : w[3]
      printf "%s\t%s\t%d\n", id, name, NR; want = 0
    }
  ' "$f")
done
[ "${#names[@]}" -gt 0 ] || fail "no obligation lemmas found"
jobs="$(nproc 2>/dev/null || echo 2)"; [ "$jobs" -le 4 ] || jobs=4
for ((j = 0; j < jobs; j++)); do
  echo "From AVA Require Import ${modules[*]}." >"$build/Assumptions$j.v"
done
for i in "${!names[@]}"; do
  read -r id f name <<<"${names[$i]}"
  printf 'Goal True. idtac "@@ %03d %s %s %s". Abort.\nPrint Assumptions %s.\n' \
    "$i" "$id" "$f" "$name" "${f%.v}.$name" >>"$build/Assumptions$((i % jobs)).v"
done
pids=()
for ((j = 0; j < jobs; j++)); do
  coqc -q -w -ambiguous-paths -Q . AVA "$build/Assumptions$j.v" >"$build/assumptions$j.raw" &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || fail "Print Assumptions failed"; done
# Put the blocks back in the order of the files and lemmas.
awk '/^@@ / { i = $2 + 0 } { block[i] = block[i] $0 "\n"; if (i + 1 > n) n = i + 1 }
     END { for (k = 0; k < n; k++) printf "%s", block[k] }' \
  "$build"/assumptions[0-9]*.raw >"$build/assumptions.raw"
{
  echo "# Print Assumptions of every obligation lemma of proofs/coq/ (written by check.sh)."
  echo "# Allowed: ${allowed[*]}"
  sed 's/^@@ [0-9]* \([^ ]*\) \([^ ]*\) \([^ ]*\)$/\n== \1 (\2, \3)/' "$build/assumptions.raw"
} >"$out"

# Every lemma must have its block, and no axiom but the allowed ones may appear.
blocks="$(grep -c '^@@ ' "$build/assumptions.raw" || true)"
[ "$blocks" -eq "${#names[@]}" ] || fail "expected ${#names[@]} Print Assumptions blocks, got $blocks"
# Every line that is not indented must be a block marker, a header of Print Assumptions, or
# the name of an allowed axiom; anything else (another axiom, "Section Variables", ...) fails.
used=""
while IFS= read -r line; do
  case "$line" in
    "@@ "* | "Axioms:" | "Closed under the global context" | "") continue ;;
    [[:space:]]*) continue ;;
  esac
  name="${line%% *}"
  ok=0
  for b in "${allowed[@]}"; do [ "$name" = "$b" ] && ok=1; done
  [ "$ok" -eq 1 ] || fail "an obligation lemma rests on: $line (see $out)"
  case " $used " in *" $name "*) ;; *) used="$used $name" ;; esac
done <"$build/assumptions.raw"

# Every lemma checked: one libtest-like line each, which `ava obligations` reads from the log
# (`.ci/run` appends this output to target/ava-test.log).
echo "     Running proofs/coq/check.sh"
for entry in "${names[@]}"; do
  read -r _id f name <<<"$entry"
  echo "test proofs/coq/$f::$name ... ok"
done
echo "check.sh: ${#order[@]} files compiled, ${#names[@]} obligation lemmas, axioms used:$used"
echo "check.sh: Print Assumptions written to $out"
echo "check.sh: ${SECONDS}s (compiling ${compiled}s)"
