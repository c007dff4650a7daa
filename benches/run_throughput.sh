#!/usr/bin/env bash
# End-to-end throughput and peak memory of `modelsight run` (BENCHMARKS.md):
# MCAP to report.json, raw (uncompressed or zstd chunks) and JPEG frames, 1 and 2 threads, 1,000- and
# 10,000-frame logs of the dev set's photoreal frames (benches/make_long_log.py).
#
#   benches/run_throughput.sh [WORKDIR] [SIZES]     (default /tmp/ms-bench, "1000 10000")
#
# Needs: a release build (cargo build --release), GNU time (/usr/bin/time),
# python3 with mcap, mcap-ros2-support, pillow, numpy, and ../shared/dev-set.
# The 10,000-frame raw logs take about 9.4 GB (uncompressed) and 3 GB (zstd) of disk.
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/ms-bench}
sizes=${2:-"1000 10000"}
mkdir -p "$work"
bin=target/release/modelsight
printf '%-6s %-6s %-5s %10s %10s %9s %12s\n' frames format jobs "file MB" "wall s" "frames/s" "peak RSS MB"
for n in $sizes; do
  for fmt in jpeg raw raw-zstd; do
    log="$work/$fmt-$n.mcap"
    [ -f "$log" ] || python3 benches/make_long_log.py "$n" "$log" "--$fmt" >/dev/null
    mb=$(( $(stat -c %s "$log") / 1000000 ))
    for jobs in 1 2; do
      out="$work/out-$fmt-$n-$jobs"
      /usr/bin/time -f '%e %M' -o "$work/time" "$bin" run "$log" \
        --world worlds/spanagel-5th.ron --camera cameras/yamabico-jvc.ron \
        --jobs "$jobs" -o "$out" >/dev/null 2>&1 || true
      read -r wall rss <"$work/time"
      fps=$(python3 -c "print(round($n / $wall))")
      printf '%-6s %-6s %-5s %10s %10s %9s %12s\n' "$n" "$fmt" "$jobs" "$mb" "$wall" "$fps" "$(( rss / 1024 ))"
    done
  done
done
