"""Renders a dataset — N scenes x M views; per view the colour image, depth, object ids, the
intrinsics K and the pose — through Ray: one pbr-gl Renderer per worker (a Ray actor, which
keeps its GL context and its last upload between tasks), the scenes spread over the workers.
Then the same renders in this process alone, for the throughput against one process, and a
check that both gave the same bytes (rendering is deterministic on the software device).

    python3 examples/python/ray_dataset.py --scenes 8 --views 6 --workers 2 --size 256 --out dataset

Writes OUT/scene-S-view-V.npz (color, depth, ids, K, pose) and OUT/index.json (each scene's
id table). Needs `pip install ./python ray`. `--address auto` joins a running cluster instead
of starting a local one of --workers CPUs.
"""

import argparse
import json
import math
import pathlib
import random
import time

import numpy as np

import pbr_gl

SHAPES = ("sphere", "cube", "torus")


def make_scene(seed: int) -> pbr_gl.Scene:
    """A floor and 3 to 6 objects of random shapes, materials and places, under one sun and
    the generated studio environment: scene `seed`, the same on every worker."""
    rng = random.Random(seed)
    scene = pbr_gl.Scene.empty()
    scene.add_shape("plane", size=8, albedo=(0.5, 0.5, 0.5), roughness=0.8)
    for i in range(rng.randint(3, 6)):
        size = rng.uniform(0.4, 0.9)
        pose = np.eye(4)
        pose[:3, 3] = (rng.uniform(-1.5, 1.5), size / 2, rng.uniform(-1.5, 1.5))
        scene.add_shape(
            rng.choice(SHAPES), size=size, name=f"object-{i}",
            albedo=tuple(rng.uniform(0.05, 0.95) for _ in range(3)),
            metalness=rng.choice((0.0, 1.0)), roughness=rng.uniform(0.2, 0.9), pose=pose,
        )
    scene.add_light("directional", direction=(rng.uniform(-1, 1), -1.5, rng.uniform(-1, 1)), intensity=3)
    scene.set_environment("studio", intensity=0.6)
    return scene


def cameras(seed: int, views: int):
    rng = random.Random(seed * 7919 + 1)
    for v in range(views):
        a = 2 * math.pi * (v + rng.random() * 0.5) / views
        eye = (4.5 * math.sin(a), rng.uniform(1.5, 3.0), 4.5 * math.cos(a))
        yield pbr_gl.Camera.look_at(eye, (0, 0.3, 0), yfov_deg=45)


def render_scene(renderer, seed, views, size):
    """Every view of scene `seed`: a list of dicts of arrays, and the scene's id table."""
    scene = make_scene(seed)
    out, table = [], {}
    for cam in cameras(seed, views):
        o = renderer.render(scene, cam, width=size, height=size, outputs=("color", "depth", "ids"))
        out.append({"color": o.color, "depth": o.depth, "ids": o.ids, "K": o.K, "pose": o.pose})
        table = o.id_table
    return out, table


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", type=int, default=8)
    p.add_argument("--views", type=int, default=6)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("dataset"))
    p.add_argument("--address", default=None, help="a running Ray cluster's (default: start a local one)")
    a = p.parse_args()

    import ray

    if a.address:
        ray.init(address=a.address)
    else:
        ray.init(num_cpus=a.workers, include_dashboard=False, log_to_driver=False)

    @ray.remote(num_cpus=1)
    class Worker:
        def __init__(self):
            self.renderer = pbr_gl.Renderer()

        def render(self, seed):
            return seed, *render_scene(self.renderer, seed, a.views, a.size)

    workers = [Worker.remote() for _ in range(a.workers)]
    ray.get([w.render.remote(0) for w in workers])  # each worker's context and programs ready
    start = time.perf_counter()
    pending = [workers[s % a.workers].render.remote(s) for s in range(a.scenes)]
    a.out.mkdir(parents=True, exist_ok=True)
    index, distributed = {}, {}
    for seed, views, table in ray.get(pending):
        distributed[seed] = views
        index[seed] = table
        for v, arrays in enumerate(views):
            np.savez_compressed(a.out / f"scene-{seed}-view-{v}.npz", **arrays)
    took_ray = time.perf_counter() - start
    (a.out / "index.json").write_text(json.dumps({str(k): v for k, v in index.items()}, indent=1))
    ray.shutdown()

    with pbr_gl.Renderer() as r:
        render_scene(r, 0, 1, a.size)  # the same warm-up as each worker's
        start = time.perf_counter()
        alone = {s: render_scene(r, s, a.views, a.size)[0] for s in range(a.scenes)}
        took_alone = time.perf_counter() - start

    same = all(
        np.array_equal(x[k], y[k])
        for s in alone for x, y in zip(alone[s], distributed[s]) for k in ("color", "depth", "ids")
    )
    n = a.scenes * a.views
    print(f"{n} views of {a.scenes} scenes at {a.size}²: Ray with {a.workers} workers "
          f"{n / took_ray:.1f} views/s, one process {n / took_alone:.1f} views/s "
          f"({took_alone / took_ray:.2f}x); the same bytes: {same}")
    if not same:
        raise SystemExit("the distributed renders differ from the single process's")


if __name__ == "__main__":
    main()
