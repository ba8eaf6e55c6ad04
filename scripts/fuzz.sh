#!/usr/bin/env bash
# Long fuzzing campaign of every target (docs/fuzzing.md).
#   scripts/fuzz.sh [CASES] [SECS]
# CASES: cases per target (default 100000); SECS: stop each target after this many seconds
# (default: no limit). TARGETS="scene stl" limits the run to some targets. Prints, per target, the
# executions, the time and the crashes found; a crash (panic, hang, abort or bad result) leaves its
# smallest reproducer in fuzz/crashes/. Exit status 1 if any target found one.
set -u
cd "$(dirname "$0")/.."
CASES=${1:-100000}
SECS=${2:-}
ALL="scene scene-gen stl particles-csv particles-vtp particles-liggghts checkpoint checkpoint-payload"
TARGETS=${TARGETS:-$ALL}

# target → test file and test name
test_of() {
    case $1 in
        scene) echo "fuzz_scene fuzz_scene_mutated" ;;
        scene-gen) echo "fuzz_scene fuzz_scene_generated" ;;
        stl) echo "fuzz_stl fuzz_stl_mutated" ;;
        particles-csv) echo "fuzz_particles fuzz_particles_csv" ;;
        particles-vtp) echo "fuzz_particles fuzz_particles_vtp" ;;
        particles-liggghts) echo "fuzz_particles fuzz_particles_liggghts" ;;
        checkpoint) echo "fuzz_checkpoint fuzz_checkpoint_mutated" ;;
        checkpoint-payload) echo "fuzz_checkpoint fuzz_checkpoint_payload" ;;
        *) echo "unknown target $1" >&2; exit 2 ;;
    esac
}

# Build once; run the test executables themselves, so that editing the sources meanwhile changes
# nothing in this campaign.
BUILD=$(cargo test --release -p grains-core --test fuzz_scene --test fuzz_stl --test fuzz_particles --test fuzz_checkpoint --no-run 2>&1) \
    || { echo "$BUILD"; exit 2; }
exe_of() { sed -nE "s|.*Executable tests/$1\.rs \((.*)\)|\1|p" <<<"$BUILD"; }
mkdir -p fuzz/crashes
LOGDIR=$(mktemp -d)
FOUND=0
SUMMARY=""
for t in $TARGETS; do
    read -r file name <<<"$(test_of "$t")"
    log="$LOGDIR/$t.log"
    echo "== $t ($CASES cases${SECS:+, at most $SECS s}) =="
    start=$(date +%s)
    GRAINS_FUZZ_CASES=$CASES GRAINS_FUZZ_SECS=${SECS:-inf} \
        "$(exe_of "$file")" "$name" --exact --nocapture --test-threads=1 >"$log" 2>&1
    rc=$?
    wall=$(( $(date +%s) - start ))
    lines=$(grep '^FUZZ RESULT' "$log")
    if [ -z "$lines" ]; then
        # No summary: the process died (a hang stopped by the watchdog, an abort, a failed allocation).
        FOUND=1
        why=$(grep -m1 -E 'FUZZ HANG|memory allocation|SIGABRT|SIGSEGV|signal' "$log" || tail -n 3 "$log")
        cur=fuzz/crashes/$t-current
        SUMMARY+=$(printf '%-24s died after %ss (rc %s): %s; last input: %s' "$t" "$wall" "$rc" "$why" "$cur")$'\n'
        continue
    fi
    while read -r line; do
        target=$(sed -E 's/.*target=([^ ]+).*/\1/' <<<"$line")
        execs=$(sed -E 's/.*execs=([0-9]+).*/\1/' <<<"$line")
        secs=$(sed -E 's/.*secs=([0-9.]+).*/\1/' <<<"$line")
        crashes=$(sed -E 's/.*crashes=([0-9]+).*/\1/' <<<"$line")
        extra=""
        if [ "$crashes" != 0 ]; then
            FOUND=1
            extra=" -> $(ls -t fuzz/crashes/"$target"-*-latest 2>/dev/null | head -n 1)"
            grep -m1 -E "panic|$target:" "$log" | cut -c1-300
        fi
        SUMMARY+=$(printf '%-24s execs %-9s time %7ss crashes %s%s' "$target" "$execs" "$secs" "$crashes" "$extra")$'\n'
    done <<<"$lines"
    rm -f fuzz/crashes/"$t"-current fuzz/crashes/"$t"-one-current
done
echo
echo "== fuzz summary (logs in $LOGDIR) =="
printf '%s' "$SUMMARY"
exit $FOUND
