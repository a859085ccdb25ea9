"""One renderer per thread works, a shared one takes turns, and the GIL is released while
rendering (another Python thread runs meanwhile)."""

import threading
import time

import numpy as np

import pbr_gl


def scene(k):
    s = pbr_gl.Scene.default()
    s.camera = pbr_gl.Camera.orbit(theta_deg=20 + 40 * k, phi_deg=30, distance=6)
    return s


def test_a_renderer_per_thread_gives_what_one_thread_gives(renderer):
    expected = [renderer.render(scene(k), width=64, height=64).color for k in range(4)]
    got = [None] * 4
    errors = []

    def work(k):
        try:
            with pbr_gl.Renderer() as r:
                got[k] = r.render(scene(k), width=64, height=64).color
        except Exception as e:  # reported below, on the main thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for k in range(4):
        assert np.array_equal(got[k], expected[k])


def test_a_shared_renderer_takes_turns(renderer):
    expected = renderer.render(scene(1), width=48, height=48).color
    results = []

    def work():
        for _ in range(3):
            results.append(renderer.render(scene(1), width=48, height=48).color)

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 9
    assert all(np.array_equal(r, expected) for r in results)


def test_the_gil_is_released_while_rendering(renderer):
    big = scene(0)
    renderer.render(big, width=16, height=16)  # compile the programs first
    ticks = 0
    stop = threading.Event()

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    renderer.render(big, width=512, height=512)
    took = time.perf_counter() - start
    stop.set()
    t.join()
    # Held, the GIL would starve the counter for the whole render; released, it ticks on.
    assert ticks > 0.25 * took / 0.001 * 0.5, (ticks, took)
