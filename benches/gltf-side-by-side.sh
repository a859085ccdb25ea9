#!/bin/sh
# pbr-gl against Open3D 0.19 on loading and rendering glTF files in a library, headless, each
# 256x256, alternating twice: the comparison of docs/performance.md. Only ratios within one run
# mean anything on a shared machine.
#
#   benches/gltf-side-by-side.sh FILE.gltf...
#
# Needs `pip install open3d==0.19.0` (Open3D renders through EGL: EGL_PLATFORM=surfaceless).
set -eu
[ $# -gt 0 ] || { echo "usage: benches/gltf-side-by-side.sh FILE.gltf..." >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
cargo build --release --manifest-path "$root/Cargo.toml" --example gltf_load_render
for run in 1 2; do
    echo "## run $run"
    EGL_PLATFORM=surfaceless python3 "$root/benches/open3d_gltf.py" "$@"
    "$root/target/release/examples/gltf_load_render" "$@"
done
