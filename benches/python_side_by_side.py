"""pbr-gl's Python package against pyrender and Open3D 0.19 on one glTF model and one camera
path, each engine in a fresh process, alternating (docs/performance.md, "From Python").

For each engine, in a fresh process: the time from before `import` to the first 256x256
image in a numpy array (start-up), then 100 renders at 256x256 with the camera moved round
the model and each image read back into numpy; in another, 10 at 1024x1024 (Open3D's
renderer has one size a process); and the peak resident memory of either. Colour only (pyrender also returns depth: it always reads it back), and
colour + depth for pbr-gl beside it.

pbr-gl runs in the glTF file's own look (the viewer look: the room environment, PBR
Neutral, 4x MSAA: one shaded sample a pixel, as pyrender's 4x MSAA shades), and beside it
with SSAA 2 x 2 instead (`pbr-gl-ssaa2`: four shaded samples a pixel, the viewer look's
default before) and with FXAA (`pbr-gl-fxaa`), in the paper's look
(`pbr-gl-paper`: the original's lights and shadows, no environment, no antialiasing) and with
depth read back too (`pbr-gl+depth`); `pbr-gl-nocache` is the viewer look with no disk
cache (`Renderer(cache=False)`: the room environment precomputed by each process; the others
read it from the cache, which the first pbr-gl process of a run writes).

    python3 benches/python_side_by_side.py [--rounds 2] [--engines pbr-gl,pyrender,open3d] MODEL.gltf

With `--interleave`, the throughput alone, pyrender's and pbr-gl's (viewer look) frames
alternating in one process (no start-up or memory: those need a process each).

Needs, in the Python that runs it: pbr_gl (pip install ./python), and for the peers
`pip install "numpy<2" pyrender open3d==0.19.0`. pyrender runs on EGL
(PYOPENGL_PLATFORM=egl; 4x MSAA, an ambient light and a directional light from the camera,
no shadows), Open3D with EGL_PLATFORM=surfaceless (its default lighting). numpy's BLAS runs
one thread (OPENBLAS_NUM_THREADS=1 unless set: below, why).
"""

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time

START = time.perf_counter()

# numpy's OpenBLAS keeps its worker threads spinning (sched_yield) for a while after each call;
# pyrender inverts its camera's pose through it every frame, so on a two-core machine a
# spinning thread takes a core from llvmpipe: pyrender's own 256² frame measured 9.6-10.6 ms
# with it (OPENBLAS_NUM_THREADS=2 here) and 6.8-7.3 ms without, and interleaved it slows the
# pbr-gl frame that follows (docs/performance.md, "From Python"). One BLAS thread for every
# engine, in every process (inherited by the children); set OPENBLAS_NUM_THREADS to measure
# otherwise.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def camera_path(center, radius, n):
    """n eyes round the model, a little above it, at 2.2 x its bounding radius x 2."""
    for i in range(n):
        a = 2 * math.pi * i / n
        d = 2.2 * 2 * radius
        yield [center[0] + d * math.sin(a), center[1] + 0.3 * d, center[2] + d * math.cos(a)]


def look_at_gl(eye, target, up=(0.0, 1.0, 0.0)):
    """Camera-to-world in OpenGL's axes (looking down -z), as pyrender takes a pose."""
    import numpy as np

    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    f = target - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, u, -f, eye
    return m


def run_pbr_gl(path, variant):
    import pbr_gl

    outputs = ("color", "depth") if variant == "+depth" else ("color",)
    # `-nocache`: the room environment precomputed in this process, as before the disk cache.
    r = pbr_gl.Renderer(cache=False) if variant == "-nocache" else pbr_gl.Renderer()
    scene = pbr_gl.Scene.load(path, look="paper" if variant == "-paper" else None)
    if variant == "-fxaa":
        scene.set_render(aa="fxaa")
    if variant == "-ssaa2":
        scene.set_render(aa="ssaa2")
    lo, hi = scene.bounds
    center = [(a + b) / 2 for a, b in zip(lo, hi)]
    radius = math.dist(lo, hi) / 2

    def render(eye, size):
        cam = pbr_gl.Camera.look_at(eye, center, yfov_deg=35, near=radius * 0.05, far=radius * 50)
        return r.render(scene, cam, width=size, height=size, outputs=outputs).color

    return render, center, radius


def run_pyrender(path):
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    import numpy as np
    import pyrender
    import trimesh

    tm = trimesh.load(path)
    scene = pyrender.Scene.from_trimesh_scene(tm, ambient_light=np.full(3, 0.3))
    center = tm.bounds.mean(axis=0).tolist()
    radius = float(np.linalg.norm(tm.bounds[1] - tm.bounds[0]) / 2)
    cam = scene.add(pyrender.PerspectiveCamera(yfov=math.radians(35), znear=radius * 0.05, zfar=radius * 50))
    light = scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0))
    renderer = {}

    def render(eye, size):
        pose = look_at_gl(eye, center)
        scene.set_pose(cam, pose)
        scene.set_pose(light, pose)
        if size not in renderer:  # one renderer a size (its framebuffers are sized)
            for old in renderer.values():
                old.delete()
            renderer.clear()
            renderer[size] = pyrender.OffscreenRenderer(size, size)
        color, _depth = renderer[size].render(scene)
        return color

    return render, center, radius


def run_open3d(path, size):
    os.environ.setdefault("EGL_PLATFORM", "surfaceless")
    import numpy as np
    import open3d as o3d

    r = o3d.visualization.rendering.OffscreenRenderer(size, size)  # one a process
    r.scene.add_model("model", o3d.io.read_triangle_model(path))
    bounds = r.scene.bounding_box
    center = bounds.get_center().tolist()
    radius = float(np.linalg.norm(bounds.get_extent()) / 2)

    def render(eye, size):
        r.setup_camera(35.0, center, eye, [0.0, 1.0, 0.0])
        return np.asarray(r.render_to_image())

    return render, center, radius


def child(engine, path, size, count):
    if engine.startswith("pbr-gl"):
        render, center, radius = run_pbr_gl(path, engine[len("pbr-gl"):])
    elif engine == "pyrender":
        render, center, radius = run_pyrender(path)
    elif engine == "open3d":
        render, center, radius = run_open3d(path, size)
    else:
        raise SystemExit(f"unknown engine {engine}")
    eyes = list(camera_path(center, radius, count))
    first = render(eyes[0], size)
    start_up = time.perf_counter() - START
    assert first.shape[:2] == (size, size) and first.max() > 0, "an image with something in it"
    t = time.perf_counter()
    for eye in eyes:
        render(eye, size)
    per_frame = (time.perf_counter() - t) / len(eyes)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"start_up_s": start_up, "ms": per_frame * 1e3, "peak_mb": peak}))


def interleaved(path, round_):
    """pyrender and pbr-gl (the viewer look) in this one process, each frame of one followed by
    the same frame of the other: both see the same load, which on a shared machine moves by
    1.5x between runs minutes apart. pbr-gl renders on a thread of its own (its Renderer's),
    pyrender on this one, so their EGL contexts never meet."""
    engines = [("pyrender", *run_pyrender(path)), ("pbr-gl", *run_pbr_gl(path, ""))]
    for size, count in ((256, 100), (1024, 10)):
        times = {name: [] for name, *_ in engines}
        paths = {name: list(camera_path(c, r, count)) for name, _, c, r in engines}
        for name, render, *_ in engines:  # contexts, programs, the environment's maps
            render(paths[name][0], size)
        for i in range(count):
            for name, render, *_ in engines:
                t = time.perf_counter()
                render(paths[name][i], size)
                times[name].append(time.perf_counter() - t)
        py, ours = times["pyrender"], times["pbr-gl"]
        pairs = sorted(a / b for a, b in zip(py, ours))
        print(f"round {round_ + 1} {size}²: pyrender {statistics.mean(py) * 1e3:.1f} ms, pbr-gl "
              f"{statistics.mean(ours) * 1e3:.1f} ms a frame: throughput {sum(py) / sum(ours):.2f}x pyrender's; "
              f"frame pairs {statistics.median(pairs):.2f} [{pairs[0]:.2f}-{pairs[-1]:.2f}]", flush=True)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model")
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--engines", default="pbr-gl,pbr-gl-ssaa2,pbr-gl-fxaa,pbr-gl-paper,pbr-gl+depth,pyrender,open3d")
    p.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    p.add_argument("--interleave", action="store_true",
                   help="throughput only: pyrender and pbr-gl in one process, frame by frame")
    a = p.parse_args()
    if a.interleave:
        for round_ in range(a.rounds):
            interleaved(a.model, round_)
        return None
    if a.child:
        engine, size, count = a.child
        return child(engine, a.model, int(size), int(count))
    results = {}
    for round_ in range(a.rounds):
        for engine in a.engines.split(","):
            r = {}
            for size, count in ((256, 100), (1024, 10)):
                out = subprocess.run([sys.executable, __file__, a.model, "--child", engine, str(size), str(count)],
                                     capture_output=True, text=True)
                if out.returncode != 0:
                    print(f"{engine} at {size}²: failed: {out.stderr.strip().splitlines()[-1:]}", file=sys.stderr)
                    break
                r[size] = json.loads(out.stdout.strip().splitlines()[-1])
            else:
                row = {"start_up_s": r[256]["start_up_s"], "ms_256": r[256]["ms"], "ms_1024": r[1024]["ms"],
                       "peak_mb": max(r[256]["peak_mb"], r[1024]["peak_mb"])}
                results.setdefault(engine, []).append(row)
                print(f"round {round_ + 1} {engine}: start-up {row['start_up_s']:.2f} s, 256² {row['ms_256']:.1f} ms, "
                      f"1024² {row['ms_1024']:.1f} ms, peak {row['peak_mb']:.0f} MB", flush=True)
    print("\nengine | start-up s | 256² ms/frame | 1024² ms/frame | peak MB")
    for engine, rs in results.items():
        col = lambda k, f: " / ".join(f.format(r[k]) for r in rs)
        print(f"{engine} | {col('start_up_s', '{:.2f}')} | {col('ms_256', '{:.1f}')} | "
              f"{col('ms_1024', '{:.0f}')} | {col('peak_mb', '{:.0f}')}")
    if "pyrender" in results and "pbr-gl" in results:
        med = lambda e, k: statistics.median(r[k] for r in results[e])
        print(f"\npbr-gl / pyrender: throughput at 256² {med('pyrender', 'ms_256') / med('pbr-gl', 'ms_256'):.2f}x, "
              f"at 1024² {med('pyrender', 'ms_1024') / med('pbr-gl', 'ms_1024'):.2f}x, "
              f"start-up {med('pbr-gl', 'start_up_s') / med('pyrender', 'start_up_s'):.2f} of pyrender's")


if __name__ == "__main__":
    main()
