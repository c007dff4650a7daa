#!/usr/bin/env bash
# usage: fuzz/seeds.sh TARGET DIR
# Write the seeds of a fuzz target that come from the repository's own files
# into DIR (made if missing), so that no copy of them is committed:
#   ron_files  every shipped and test RON file behind kind byte 5 (no
#              opening added: the file starts with its own kind)
#   ron_fmt    every shipped and test RON file, as it is
#   legacy_c   the shipped legacy C world
#   mcap_read  the MCAP fixtures of tests/record.rs (ROS 2 from two writers,
#              Foxglove protobuf)
#   sonar_segments  the first 4000 bytes of the bundled sonar map, as CSV
#              (byte 0) and orthogonal CSV (byte 4)
# Other targets have no derived seeds; their committed ones are in seeds/TARGET.
set -euo pipefail
target=$1
out=$2
repo="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$out"
case "$target" in
    ron_files)
        for f in "$repo"/worlds/*.ron "$repo"/cameras/*.ron "$repo"/tests/data/valid/*.ron \
            "$repo"/tests/data/boxes.ron "$repo"/tests/data/scenarios/*.ron; do
            { printf '\005'; cat "$f"; } > "$out/$(basename "$(dirname "$f")")-$(basename "$f")"
        done
        ;;
    ron_fmt)
        for f in "$repo"/worlds/*.ron "$repo"/cameras/*.ron "$repo"/runs/*.ron "$repo"/tests/data/valid/*.ron \
            "$repo"/tests/data/boxes.ron "$repo"/tests/data/scenarios/*.ron; do
            cp "$f" "$out/$(basename "$(dirname "$f")")-$(basename "$f")"
        done
        ;;
    legacy_c) cp "$repo"/worlds/legacy/*.h "$out"/ ;;
    sonar_segments)
        { printf '\000'; head -c 4000 "$repo"/worlds/sonar/spanagel-hall.csv; } > "$out/hall.csv"
        { printf '\004'; head -c 4000 "$repo"/worlds/sonar/spanagel-hall.csv; } > "$out/hall-orthogonal.csv"
        ;;
    mcap_read) cp "$repo"/tests/data/mcap/{ros2,rosbags,foxglove}_small.mcap "$out"/ ;;
esac
