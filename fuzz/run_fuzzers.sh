#!/bin/sh
# Runs each libFuzzer target on a scratch copy of its committed seed corpus.
#   fuzz/run_fuzzers.sh FUZZ_DIR LIMIT NAME...
# LIMIT is "seconds=N" (make fuzz) or "runs=N" with a fixed seed (make test:
# the same inputs every time). A crash, leak, sanitizer report or timeout
# stops with exit 1 and leaves the input in FUZZ_DIR/artifacts.
set -eu
dir=$1 limit=$2
shift 2
case $limit in
  seconds=*) flags="-max_total_time=${limit#seconds=}" ;;
  runs=*) flags="-runs=${limit#runs=} -seed=1" ;;
  *) echo "run_fuzzers: LIMIT must be seconds=N or runs=N, got '$limit'" >&2; exit 2 ;;
esac
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$dir/artifacts"
for name in "$@"; do
  corpus="$dir/corpus/$name"
  rm -rf "$corpus" && mkdir -p "$corpus" && cp "$here/corpus/$name/"* "$corpus/"
  log="$dir/artifacts/$name.log"
  # shellcheck disable=SC2086
  if "$dir/bin/${name}_fuzzer" $flags -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$dir/artifacts/$name-" "$corpus" > "$log" 2>&1; then
    echo "fuzz $name: $(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | sed 's/[[:space:]]\+/ /g') ($limit)"
  else
    tail -40 "$log" >&2
    echo "fuzz $name: FAILED — input and log in $dir/artifacts (add the input to fuzz/corpus/$name once fixed)" >&2
    exit 1
  fi
done
