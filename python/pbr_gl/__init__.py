"""pbr-gl from Python: headless physically based rendering (Jameson & Sartor 2017) on
OpenGL 3.3 through EGL, with no window and no X server (Mesa's software rasterizer by
default), into numpy arrays: colour, HDR radiance, depth, normals and object ids.

    import pbr_gl
    r = pbr_gl.Renderer()
    scene = pbr_gl.Scene.load("model.glb")
    cam = pbr_gl.Camera.look_at(eye=(0, 1, 3), target=(0, 0, 0))
    out = r.render(scene, cam, width=640, height=480, outputs=("color", "depth", "ids"))
    out.color  # (480, 640, 4) uint8

The full API: docs/python.md in the repository.
"""

from ._pbr_gl import (
    Camera,
    DeviceError,
    Error,
    FileError,
    Output,
    Renderer,
    Scene,
    __version__,
)

__all__ = [
    "Camera",
    "DeviceError",
    "Error",
    "FileError",
    "Output",
    "Renderer",
    "Scene",
    "__version__",
]
