#!/usr/bin/env bash
# Runs every cargo-fuzz target of steerfeel for a set time each, one after the other, from its
# seeds (fuzz/seeds/<target>/: the repository's own files and a few written for the target) and
# its corpus (fuzz/corpus/<target>/: what the fuzzer found that adds coverage). Afterwards the
# corpus is minimised with `cargo fuzz cmin` and inputs over KEEP_BYTES (default 1024) are
# dropped, which costs a few per cent of the features and keeps the corpus a few hundred KB.
#
#   fuzz/run.sh [SECONDS]          # default 600 s per target
#
# Needs cargo-fuzz (`cargo install cargo-fuzz --locked`) and a C++ compiler (libFuzzer is built
# from source). cargo-fuzz wants a nightly toolchain for `-Z sanitizer`; on a stable one this
# script sets RUSTC_BOOTSTRAP=1, which lets stable rustc take the nightly flags. A crash, an
# abort or an input slower than 10 s stops that target's run and leaves the input in
# fuzz/artifacts/<target>/; the script goes on with the next target and exits 1 at the end.
# CARGO_TARGET_DIR, if set, is where the targets are built.
set -u
cd "$(dirname "$0")"

# All in a function, so bash has read the whole script before it runs any of it.
main() {
    seconds="${1:-600}"
    case "$seconds" in
        '' | *[!0-9]*) echo "usage: fuzz/run.sh [SECONDS]" >&2; exit 2 ;;
    esac
    if ! rustc --version | grep -q nightly; then
        export RUSTC_BOOTSTRAP=1
    fi
    target_dir=()
    if [ -n "${CARGO_TARGET_DIR:-}" ]; then
        target_dir=(--target-dir "$CARGO_TARGET_DIR")
    fi
    cargo fuzz build "${target_dir[@]}" || exit 1
    failed=()
    for target in $(cargo fuzz list); do
        mkdir -p "corpus/$target"
        echo "== $target: ${seconds} s"
        start=$(date +%s)
        if nice cargo fuzz run "${target_dir[@]}" "$target" "corpus/$target" "seeds/$target" -- \
            -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1; then
            status=ok
        else
            status=FAILED
            failed+=("$target")
        fi
        elapsed=$(( $(date +%s) - start ))
        nice cargo fuzz cmin "${target_dir[@]}" "$target" "corpus/$target" > /dev/null 2>&1 \
            || echo "   cmin of $target failed" >&2
        find "corpus/$target" -type f -size +"${KEEP_BYTES:-1024}"c -delete
        files=$(find "corpus/$target" -type f | wc -l)
        bytes=$(find "corpus/$target" -type f -printf '%s\n' | awk '{ s += $1 } END { print s + 0 }')
        echo "== $target: $status after ${elapsed} s; corpus ${files} files, $(( bytes / 1024 )) KB"
    done
    if [ ${#failed[@]} -gt 0 ]; then
        echo "findings in: ${failed[*]} (inputs in fuzz/artifacts/)" >&2
        exit 1
    fi
    echo "no finding in $seconds s per target"
}

main "$@"
