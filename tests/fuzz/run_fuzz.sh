#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz. Builds the fuzz preset first unless --no-build.
#   tests/fuzz/run_fuzz.sh --replay [-j N] [TARGET...]           what `make test` runs
#   tests/fuzz/run_fuzz.sh [--time SECONDS] [--keep-going] [-j N] [TARGET...]   `make fuzz`
#   tests/fuzz/run_fuzz.sh --merge [TARGET...]                   `make fuzz-merge`
# -j N (or JOBS=N): N targets at once, each a single process (2 cores: -j 2).
# --replay: the CI step, the same test in every checkout at any path: every target runs each
#   committed input exactly once -- tests/fuzz/seeds/<t>/ (hand-written seeds and the inputs of
#   past findings, regress-*), tests/fuzz/corpus/<t>/ (the corpus the exploratory runs grew,
#   minimized by --merge) and the seeds make_seeds generated in the build -- with no mutation.
#   One line per target: inputs, bytes, a digest of the inputs and the result; no timings, so
#   the output of two runs can be compared with diff. Any crash, sanitizer report, timeout or
#   failed property is a finding: exit 1.
# --time S (default 60): exploration, S seconds per target from the seeds, the committed corpus
#   and the kept corpus build/fuzz/corpus/<t> (it grows between runs). What it tries depends
#   on the machine, the path and the time: it finds new bugs, it is not a gate.
#   --keep-going: libFuzzer fork mode, which records every crash in build/fuzz/fuzz-artifacts
#   and goes on until the time is up (for the long runs).
# --merge: the inputs of build/fuzz/corpus/<t> that add coverage to tests/fuzz/corpus/<t> are
#   copied there (libFuzzer -merge=1), to be committed; a finding's input goes to
#   tests/fuzz/seeds/<t>/regress-<what> by hand, with its fix and a unit test.
# Logs in build/fuzz/fuzz-logs, crash inputs in build/fuzz/fuzz-artifacts. Runs at nice 19:
# the machine is shared.
set -euo pipefail
cd "$(dirname "$0")/../.."
TIME=60
BUILD=1
KEEP=0
MODE=explore
PAR=${JOBS:-1}
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --time) TIME=$2; shift 2 ;;
    --no-build) BUILD=0; shift ;;
    --keep-going) KEEP=1; shift ;;
    --replay) MODE=replay; shift ;;
    --merge) MODE=merge; shift ;;
    -j) PAR=$2; shift 2 ;;
    -j[0-9]*) PAR=${1#-j}; shift ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    -*) echo "fuzz: unknown option $1 (--help)"; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
case "$PAR" in ''|*[!0-9]*|0) echo "fuzz: -j needs a positive number, got '$PAR'"; exit 2 ;; esac
case "$TIME" in ''|*[!0-9]*|0) echo "fuzz: --time needs a positive number of seconds, got '$TIME'"; exit 2 ;; esac
B=build/fuzz
if ! command -v clang++-14 >/dev/null 2>&1; then
  echo "fuzz: clang++-14 not found (apt-get install clang-14 libclang-rt-14-dev): fuzzing skipped"
  exit 0
fi
if [ "$BUILD" = 1 ]; then
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j "${BUILD_JOBS:-${JOBS:-2}}" >/dev/null
fi
if [ ${#targets[@]} -eq 0 ]; then
  for f in tests/fuzz/fuzz_*.cpp; do n=$(basename "$f" .cpp); targets+=("${n#fuzz_}"); done
fi
mkdir -p "$B/fuzz-logs" "$B/fuzz-artifacts"
for t in "${targets[@]}"; do
  [ -x "$B/tests/fuzz/fuzz_$t" ] || { echo "fuzz: no target $B/tests/fuzz/fuzz_$t"; exit 2; }
done
export LC_ALL=C
# libFuzzer options every mode shares: a 10 s timeout per input, 2 GB of memory.
common=(-timeout=10 -rss_limit_mb=2048)

# The committed and generated inputs of target $1, one path per line, sorted.
inputs_of() {
  local d
  for d in "tests/fuzz/seeds/$1" "tests/fuzz/corpus/$1" "$B/tests/fuzz/seeds/$1"; do
    if [ -d "$d" ]; then find "$d" -type f; fi
  done | sort
}

# --replay of one target: each input once (libFuzzer runs the files it is given and exits).
replay_one() {
  local t=$1 exe="$B/tests/fuzz/fuzz_$t" log="$B/fuzz-logs/$t.log" sum="$B/fuzz-logs/$t.summary"
  local list="$B/fuzz-logs/$t.inputs" n bytes digest rc=0
  inputs_of "$t" >"$list"
  n=$(wc -l <"$list")
  if [ "$n" = 0 ]; then
    echo "fuzz: $t has no inputs to replay" >"$sum"
    return 1
  fi
  bytes=$(tr '\n' '\0' <"$list" | xargs -0 cat | wc -c)
  # What was replayed, independent of the checkout's path: the sorted contents' hashes.
  digest=$(tr '\n' '\0' <"$list" | xargs -0 sha256sum | cut -d' ' -f1 | sort | sha256sum | cut -c1-16)
  : >"$log"
  tr '\n' '\0' <"$list" | LOG="$log" nice -n 19 xargs -0 -n 200 sh -c '"$0" "$@" >>"$LOG" 2>&1' \
    "$exe" "${common[@]}" || rc=$?
  if [ "$rc" != 0 ] || grep -qE '^==[0-9]+==ERROR|runtime error:|property failed|^SUMMARY:' "$log"; then
    printf '%-14s %6s %9s  %s  %s\n' "$t" "$n" "$bytes" "$digest" "FINDING" >"$sum"
    echo "fuzz: $t FAILED, see $log:" >>"$sum"
    grep -E 'Running:|ERROR|runtime error|SUMMARY|property failed|uncaught' "$log" | tail -8 | sed 's/^/    /' >>"$sum" || true
    return 1
  fi
  local ran
  ran=$(grep -c '^Executed ' "$log" || true)
  if [ "$ran" != "$n" ]; then
    printf '%-14s %6s %9s  %s  %s\n' "$t" "$n" "$bytes" "$digest" "RAN $ran OF $n" >"$sum"
    return 1
  fi
  printf '%-14s %6s %9s  %s  %s\n' "$t" "$n" "$bytes" "$digest" "none" >"$sum"
  return 0
}

# --time (explore) of one target: libFuzzer for TIME seconds from every input and the kept corpus.
explore_one() {
  local t=$1 exe="$B/tests/fuzz/fuzz_$t" corpus="$B/corpus/$t"
  local log="$B/fuzz-logs/$t.log" sum="$B/fuzz-logs/$t.summary" rc=0
  mkdir -p "$corpus"
  local dirs=("$corpus") d
  for d in "tests/fuzz/seeds/$t" "tests/fuzz/corpus/$t" "$B/tests/fuzz/seeds/$t"; do
    if [ -d "$d" ]; then dirs+=("$d"); fi
  done
  local extra=()
  [ -f "tests/fuzz/dict/$t.dict" ] && extra+=("-dict=tests/fuzz/dict/$t.dict")
  [ "$KEEP" = 1 ] && extra+=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  nice -n 19 "$exe" -max_total_time="$TIME" "${common[@]}" -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$B/fuzz-artifacts/$t-" "${extra[@]}" "${dirs[@]}" >"$log" 2>&1 || rc=$?
  local last execs secs cov ft corp crashes rate
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  [ -n "$execs" ] || execs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<<"$last")
  secs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | awk '{print $5}' | tail -1 || true)
  [ -n "$secs" ] || secs=$(sed -n 's/.*time: \([0-9]*\)s.*/\1/p' <<<"$last")
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.*corp: \([0-9]*\)\/\([0-9]*[bKM]*\).*/\1 \2/p' <<<"$last")
  [ -n "$corp" ] || corp="$(sed -n 's/.*corp: \([0-9]*\).*/\1/p' <<<"$last") $(du -sb "$corpus" | cut -f1)B"
  crashes=$(sed -n 's/.*oom\/timeout\/crash: \([0-9\/]*\).*/\1/p' <<<"$last")
  if [ -n "$crashes" ] && [ "$crashes" != "0/0/0" ]; then rc=1; fi
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  # shellcheck disable=SC2086
  printf '%-14s %6s %12s %8s %8s %7s %9s %s\n' "$t" "${secs:-?}" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" ${corp:-? ?} >"$sum"
  if [ "$rc" != 0 ]; then
    echo "fuzz: $t FAILED (exit $rc), see $log:" >>"$sum"
    grep -E 'ERROR|SUMMARY|property failed|Test unit written|uncaught' "$log" | head -8 | sed 's/^/    /' >>"$sum" || true
    return 1
  fi
  return 0
}

# --merge of one target: what build/fuzz/corpus/<t> adds to tests/fuzz/corpus/<t>.
merge_one() {
  local t=$1 exe="$B/tests/fuzz/fuzz_$t" dst="tests/fuzz/corpus/$t" src="$B/corpus/$t"
  local log="$B/fuzz-logs/$t.merge.log" sum="$B/fuzz-logs/$t.summary" before after
  mkdir -p "$dst"
  before=$(find "$dst" -type f | wc -l)
  if [ ! -d "$src" ]; then
    printf '%-14s %s\n' "$t" "no kept corpus ($src): run make fuzz first" >"$sum"
    return 0
  fi
  nice -n 19 "$exe" -merge=1 "${common[@]}" -max_len=65536 "$dst" "$src" >"$log" 2>&1 || {
    printf '%-14s %s\n' "$t" "merge FAILED, see $log" >"$sum"; return 1; }
  after=$(find "$dst" -type f | wc -l)
  printf '%-14s %6s -> %6s inputs, %s bytes\n' "$t" "$before" "$after" "$(du -sb "$dst" | cut -f1)" >"$sum"
}

case $MODE in
  replay) run=replay_one
          printf '%-14s %6s %9s  %-16s  %s\n' target inputs bytes digest findings ;;
  merge) run=merge_one; PAR=1 ;;
  *) run=explore_one
     printf '%-14s %6s %12s %8s %8s %7s %9s  %s\n' target seconds executions exec/s cov ft corpus "corpus bytes" ;;
esac
failed=()
start_s=$(date +%s)
# At most PAR targets at once. A line is printed when its target ends (replay: in the order of
# the targets, so that the output does not depend on which one finishes first).
declare -A target_of=()
declare -A done_of=()
next=0
finished=0
printed=0
while [ "$finished" -lt ${#targets[@]} ]; do
  while [ "$next" -lt ${#targets[@]} ] && [ ${#target_of[@]} -lt "$PAR" ]; do
    t=${targets[$next]}
    rm -f "$B/fuzz-logs/$t.summary"
    $run "$t" &
    target_of[$!]=$t
    next=$((next + 1))
  done
  rc=0
  pid=
  wait -n -p pid "${!target_of[@]}" || rc=$?
  t=${target_of[$pid]}
  unset "target_of[$pid]"
  done_of[$t]=1
  [ "$rc" = 0 ] || failed+=("$t")
  finished=$((finished + 1))
  if [ "$MODE" = replay ]; then
    while [ "$printed" -lt ${#targets[@]} ] && [ -n "${done_of[${targets[$printed]}]:-}" ]; do
      cat "$B/fuzz-logs/${targets[$printed]}.summary" 2>/dev/null || echo "${targets[$printed]}: no summary"
      printed=$((printed + 1))
    done
  else
    cat "$B/fuzz-logs/$t.summary" 2>/dev/null || echo "$t: no summary (see $B/fuzz-logs/$t.log)"
  fi
done
case $MODE in
  replay) echo "fuzz: ${#targets[@]} targets replayed, every committed and generated input once" ;;
  merge) echo "fuzz: merged into tests/fuzz/corpus/ (commit it): $(du -sb tests/fuzz/corpus | cut -f1) bytes" ;;
  *) echo "fuzz: ${#targets[@]} targets, $TIME s each, $PAR at a time: $(( $(date +%s) - start_s )) s wall" ;;
esac
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in: ${failed[*]}"
  exit 1
fi
