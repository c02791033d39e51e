#!/usr/bin/env bash
# Bad input to `ptsurg sim` / `ptsurg compare`: exit code 2, exactly one line on
# stderr ("ptsurg: error: ...") naming the key or file, nothing on stdout, and
# no output directory (nor a staging directory) left behind.
#
# Usage: bash test_bad_input.sh <path-to-ptsurg> <repo-root>
set -u

PTSURG=${1:?usage: test_bad_input.sh <path-to-ptsurg> <repo-root>}
ROOT=${2:?usage: test_bad_input.sh <path-to-ptsurg> <repo-root>}
SCENARIO="$ROOT/deploy/scenarios/step.yaml"

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

failures=0
cases=0

fail() {
  echo "FAIL [$1]: $2" >&2
  failures=$((failures + 1))
}

# expect_bad NAME OUT_DIR EXPECTED_SUBSTRING -- ptsurg arguments...
expect_bad() {
  local name=$1 out=$2 expected=$3
  shift 4
  cases=$((cases + 1))
  local stdout="$TMP/stdout" stderr="$TMP/stderr"
  "$PTSURG" "$@" >"$stdout" 2>"$stderr"
  local rc=$?
  local lines
  lines=$(wc -l <"$stderr")
  [ "$rc" -eq 2 ] || fail "$name" "exit code $rc, expected 2 (stderr: $(cat "$stderr"))"
  [ "$lines" -eq 1 ] || fail "$name" "$lines stderr lines, expected 1: $(cat "$stderr")"
  head -n 1 "$stderr" | grep -q '^ptsurg: error: ' ||
    fail "$name" "stderr does not start with 'ptsurg: error: ': $(cat "$stderr")"
  grep -qF -- "$expected" "$stderr" || fail "$name" "stderr does not name '$expected': $(cat "$stderr")"
  [ ! -s "$stdout" ] || fail "$name" "unexpected stdout: $(cat "$stdout")"
  if [ -n "$out" ]; then
    [ ! -e "$out" ] || fail "$name" "--out $out exists afterwards"
    local parent
    parent=$(dirname "$out")
    if [ -d "$parent" ] && ls -A "$parent" 2>/dev/null | grep -q 'ptsurg-tmp'; then
      fail "$name" "a staging directory was left in $parent"
    fi
  fi
}

OUT="$TMP/out"
SHORT=(--set sim.duration_s=0.01)

# --- scenario files ---------------------------------------------------------
printf 'sim:\n  duration_s: [1\nname: broken\n' >"$TMP/malformed.yaml"
expect_bad "malformed YAML" "$OUT" "$TMP/malformed.yaml" -- sim "$TMP/malformed.yaml" --out "$OUT"
grep -q 'line [0-9]*, column [0-9]*' "$TMP/stderr" || fail "malformed YAML" "no line/column: $(cat "$TMP/stderr")"

sed 's/^  dt_s:/  dtt_s:/' "$SCENARIO" >"$TMP/unknown_key.yaml"
expect_bad "unknown key in file" "$OUT" "sim.dtt_s" -- sim "$TMP/unknown_key.yaml" --out "$OUT"
grep -qF "$TMP/unknown_key.yaml" "$TMP/stderr" || fail "unknown key in file" "file not named"

expect_bad "missing file" "$OUT" "$TMP/nope.yaml" -- sim "$TMP/nope.yaml" --out "$OUT"

printf 'sim:\n  dt_s: fast\n' >"$TMP/wrong_type.yaml"
expect_bad "wrong type" "$OUT" "sim.dt_s" -- sim "$TMP/wrong_type.yaml" --out "$OUT"

# --- --set overrides ----------------------------------------------------------
expect_bad "unknown key via --set" "$OUT" "observer.tp_s" -- \
  sim "$SCENARIO" --set observer.tp_s=0.2 --out "$OUT"
grep -qF -- "--set" "$TMP/stderr" || fail "unknown key via --set" "does not mention --set"

expect_bad "T_p <= 0" "$OUT" "observer.timebase.tp_s" -- \
  sim "$SCENARIO" --set observer.timebase.tp_s=0 --out "$OUT"
grep -qF "> 0" "$TMP/stderr" || fail "T_p <= 0" "allowed range not stated"

expect_bad "exponent < 2" "$OUT" "observer.timebase.exponent" -- \
  sim "$SCENARIO" --set observer.timebase.exponent=1.5 --out "$OUT"
grep -qF ">= 2" "$TMP/stderr" || fail "exponent < 2" "allowed range not stated"

expect_bad "u_max <= 0" "$OUT" "channels.u_max_nm" -- \
  sim "$SCENARIO" --set 'channels.u_max_nm=[0, 5]' --out "$OUT"

expect_bad "NaN" "$OUT" "observer.timebase.tp_s" -- \
  sim "$SCENARIO" --set observer.timebase.tp_s=.nan --out "$OUT"

expect_bad "negative delay" "$OUT" "channels.input_delay_s" -- \
  sim "$SCENARIO" --set 'channels.input_delay_s=[{offset: -0.1}, {}]' --out "$OUT"

expect_bad "unparsable --set value" "$OUT" "channels.u_max_nm" -- \
  sim "$SCENARIO" --set 'channels.u_max_nm=[5, 5' --out "$OUT"

expect_bad "--set without '='" "$OUT" "--set" -- sim "$SCENARIO" --set sim.dt_s --out "$OUT"

expect_bad "bad --set in compare" "$OUT" "observer.timebase.tp_s" -- \
  compare "$SCENARIO" --set observer.timebase.tp_s=-1 --out "$OUT"

# --- --out ----------------------------------------------------------------------
expect_bad "unwritable --out" "/proc/ptsurg-out" "/proc/ptsurg-out" -- \
  sim "$SCENARIO" "${SHORT[@]}" --out /proc/ptsurg-out

touch "$TMP/regular_file"
expect_bad "--out under a regular file" "$TMP/regular_file/out" "$TMP/regular_file" -- \
  sim "$SCENARIO" "${SHORT[@]}" --out "$TMP/regular_file/out"

expect_bad "--out is a regular file" "" "$TMP/regular_file" -- \
  sim "$SCENARIO" "${SHORT[@]}" --out "$TMP/regular_file" --force
[ -f "$TMP/regular_file" ] || fail "--out is a regular file" "the file was removed"

expect_bad "--out parent missing" "$TMP/missing/out" "$TMP/missing" -- \
  sim "$SCENARIO" "${SHORT[@]}" --out "$TMP/missing/out"

mkdir -p "$TMP/existing" && echo keep >"$TMP/existing/metrics.json"
expect_bad "existing --out without --force" "" "--force" -- \
  sim "$SCENARIO" "${SHORT[@]}" --out "$TMP/existing"
[ "$(cat "$TMP/existing/metrics.json")" = keep ] || fail "existing --out without --force" "DIR was modified"

mkdir -p "$TMP/foreign" && echo data >"$TMP/foreign/notes.txt"
expect_bad "--force on a foreign directory" "" "not a ptsurg output" -- \
  sim "$SCENARIO" "${SHORT[@]}" --out "$TMP/foreign" --force
[ -f "$TMP/foreign/notes.txt" ] || fail "--force on a foreign directory" "DIR was modified"

expect_bad "--out ." "" "--out" -- sim "$SCENARIO" "${SHORT[@]}" --out . --force

# --- command line -----------------------------------------------------------------
expect_bad "unknown --controller" "$OUT" "--controller" -- \
  sim "$SCENARIO" --controller lqr --out "$OUT"
grep -qF "ptftc, smc, pid" "$TMP/stderr" || fail "unknown --controller" "allowed values not listed"

expect_bad "unknown controller.kind via --set" "$OUT" "controller.kind" -- \
  sim "$SCENARIO" --set controller.kind=lqr --out "$OUT"

expect_bad "unknown flag" "$OUT" "--bogus" -- sim "$SCENARIO" --bogus --out "$OUT"
expect_bad "missing --out" "" "--out" -- sim "$SCENARIO"
expect_bad "missing subcommand" "" "subcommand" --
expect_bad "unknown subcommand" "" "simulate" -- simulate "$SCENARIO" --out "$OUT"

echo "$cases cases, $failures failures"
[ "$failures" -eq 0 ]
