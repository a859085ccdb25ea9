"""Per-scene load + render of glTF files in Open3D 0.19, headless (EGL_PLATFORM=surfaceless):
one OffscreenRenderer, then for each file read_triangle_model, add_model, setup_camera and one
256x256 render_to_image. Prints each file's median over REPEATS runs: the Open3D half of
benches/gltf-side-by-side.sh.

    EGL_PLATFORM=surfaceless python3 benches/open3d_gltf.py FILE.gltf...
"""
import statistics
import sys
import time

import open3d as o3d

REPEATS = 5

start = time.perf_counter()
renderer = o3d.visualization.rendering.OffscreenRenderer(256, 256)
print(f"open3d: renderer made in {(time.perf_counter() - start) * 1e3:.0f} ms")
total = 0.0
for path in sys.argv[1:]:
    times = []
    for _ in range(REPEATS):
        t = time.perf_counter()
        model = o3d.io.read_triangle_model(path)
        renderer.scene.clear_geometry()
        renderer.scene.add_model("model", model)
        bounds = renderer.scene.bounding_box
        center = bounds.get_center()
        # From the front (+Z), framed to the bounds, as pbr-gl's viewer look frames it.
        eye = center + [0.0, 0.0, 2.2 * max(bounds.get_extent())]
        renderer.setup_camera(35.0, center, eye, [0.0, 1.0, 0.0])
        image = renderer.render_to_image()
        assert image.get_max_bound()[0] > 0
        times.append((time.perf_counter() - t) * 1e3)
    median = statistics.median(times)
    total += median
    name = path.rsplit("/", 1)[-1].rsplit(".", 1)[0]
    print(f"open3d: {name}: load + render median {median:.0f} ms (first {times[0]:.0f})")
print(f"open3d: sum of the medians {total:.0f} ms")
