#!/bin/sh
# pbr-gl against three-d on one scene, headless: the comparison of docs/performance.md.
# Only ratios within one run mean anything on a shared machine, so the peer draws pbr-gl's
# default frame after each of its own (`--interleave`, a context each) and gives the ratio
# frame pair by frame pair; twice, then `pbr-gl bench` once for pbr-gl's passes.
#
#   benches/side-by-side.sh SCENE.toml [LIGHTS] [FRAMES]
#
# SCENE.toml: a scene with constant materials (e.g. the peer scene: a floor, five spheres and
# an orbiting rig of lights); LIGHTS defaults to 1,5,10,20 and FRAMES to 10. Builds both in
# release first (the peer crate, benches/peer-threed, is outside pbr-gl's own build). pbr-gl
# draws the same lights as three-d: spot lights aimed at the scene's centre (`--spots`).
set -eu
scene=${1:?usage: benches/side-by-side.sh SCENE.toml [LIGHTS] [FRAMES]}
lights=${2:-1,5,10,20}
frames=${3:-10}
root=$(cd "$(dirname "$0")/.." && pwd)
cargo build --release --manifest-path "$root/Cargo.toml" --bin pbr-gl
CARGO_TARGET_DIR="$root/target" cargo build --release --manifest-path "$root/benches/peer-threed/Cargo.toml"
for run in 1 2; do
    echo "## run $run: three-d, each frame followed by pbr-gl's default frame"
    "$root/target/release/pbr-gl-peer-threed" "$scene" --lights "$lights" --size 1024 --frames "$frames" --interleave
done
echo "## pbr-gl's passes"
"$root/target/release/pbr-gl" bench "$scene" --lights "$lights" --size 1024 --frames "$frames" --spots
