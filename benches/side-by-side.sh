#!/bin/sh
# pbr-gl against three-d on one scene, headless, alternating twice: the comparison of
# docs/performance.md. Only ratios within one run mean anything on a shared machine.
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
    echo "## run $run: three-d"
    "$root/target/release/pbr-gl-peer-threed" "$scene" --lights "$lights" --size 1024 --frames "$frames"
    echo "## run $run: pbr-gl"
    "$root/target/release/pbr-gl" bench "$scene" --lights "$lights" --size 1024 --frames "$frames" --spots
done
