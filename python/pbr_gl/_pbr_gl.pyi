"""Type stubs of the extension module (checked against it by tests/test_stubs.py)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike]
_Vec3 = Sequence[float]
_Matrix = Union[npt.ArrayLike, Sequence[Sequence[float]]]

class Error(Exception):
    """Something pbr-gl could not do; the message says what, where and how to fix it."""

class FileError(Error):
    """An input file (scene, mesh, image, glTF, environment) could not be read or used."""

class DeviceError(Error):
    """No usable OpenGL 3.3 context through EGL, or the GL device failed."""

class Camera:
    """A look-at, orbit or calibrated (OpenCV) pinhole camera."""

    @staticmethod
    def look_at(
        eye: _Vec3,
        target: _Vec3,
        up: _Vec3 = ...,
        yfov_deg: float = 45.0,
        near: float = 0.05,
        far: float = 100.0,
    ) -> "Camera": ...
    @staticmethod
    def from_intrinsics(
        K: _Matrix,
        width: int,
        height: int,
        pose: _Matrix,
        near: float = 0.05,
        far: float = 100.0,
    ) -> "Camera": ...
    @staticmethod
    def orbit(
        target: _Vec3 = ...,
        theta_deg: float = 45.0,
        phi_deg: float = 35.264,
        distance: float = 4.0,
        yfov_deg: float = 35.0,
    ) -> "Camera": ...
    @property
    def eye(self) -> Tuple[float, float, float]: ...
    @property
    def target(self) -> Tuple[float, float, float]: ...
    @property
    def yfov_deg(self) -> float: ...
    @property
    def size(self) -> Optional[Tuple[int, int]]: ...
    @property
    def pose(self) -> npt.NDArray[np.float64]: ...
    @property
    def view_matrix(self) -> npt.NDArray[np.float64]: ...
    def intrinsics(self, width: int, height: int) -> npt.NDArray[np.float64]: ...

class Scene:
    """Objects, lights, an environment, a camera and render settings, edited in place."""

    @staticmethod
    def load(path: _Path, look: Optional[str] = None) -> "Scene": ...
    @staticmethod
    def default() -> "Scene": ...
    @staticmethod
    def empty() -> "Scene": ...
    @staticmethod
    def from_toml(text: str, base: _Path = ...) -> "Scene": ...
    def copy(self) -> "Scene": ...
    camera: Camera
    size: Tuple[int, int]
    @property
    def bounds(self) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]: ...
    @property
    def objects(self) -> List[str]: ...
    def add_mesh(
        self,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        *,
        normals: Optional[npt.ArrayLike] = None,
        uvs: Optional[npt.ArrayLike] = None,
        name: str = "mesh",
        albedo: _Vec3 = ...,
        metalness: float = 0.0,
        roughness: float = 0.5,
        emissive: Optional[_Vec3] = None,
        pose: Optional[_Matrix] = None,
    ) -> int: ...
    def add_shape(
        self,
        shape: str,
        *,
        size: float = 1.0,
        name: Optional[str] = None,
        albedo: _Vec3 = ...,
        metalness: float = 0.0,
        roughness: float = 0.5,
        emissive: Optional[_Vec3] = None,
        pose: Optional[_Matrix] = None,
    ) -> int: ...
    def add_file(self, path: _Path, *, pose: Optional[_Matrix] = None) -> List[int]: ...
    def pose(self, index: int) -> npt.NDArray[np.float64]: ...
    def set_pose(self, index: int, pose: _Matrix) -> None: ...
    def remove_object(self, index: int) -> None: ...
    def set_material(
        self,
        index: int,
        *,
        albedo: Optional[_Vec3] = None,
        metalness: Optional[float] = None,
        roughness: Optional[float] = None,
        emissive: Optional[_Vec3] = None,
    ) -> None: ...
    @property
    def lights(self) -> List[Dict[str, Any]]: ...
    def add_light(
        self,
        kind: str = "point",
        *,
        position: _Vec3 = ...,
        direction: _Vec3 = ...,
        color: _Vec3 = ...,
        intensity: float = 10.0,
        shadow: bool = True,
        inner_deg: float = 20.0,
        outer_deg: float = 30.0,
    ) -> int: ...
    def remove_light(self, index: int) -> None: ...
    def clear_lights(self) -> None: ...
    def set_environment(
        self,
        source: Optional[str],
        *,
        intensity: float = 1.0,
        rotation_deg: float = 0.0,
        background: str = "map",
    ) -> None: ...
    def set_render(self, **settings: Any) -> None: ...
    @property
    def render_settings(self) -> Dict[str, str]: ...

class Output:
    """One render's arrays, rows top-down, and its camera."""

    @property
    def color(self) -> npt.NDArray[np.uint8]: ...
    @property
    def hdr(self) -> npt.NDArray[np.float32]: ...
    @property
    def depth(self) -> npt.NDArray[np.float32]: ...
    @property
    def normal(self) -> npt.NDArray[np.float32]: ...
    @property
    def ids(self) -> npt.NDArray[np.uint32]: ...
    @property
    def id_table(self) -> Dict[int, str]: ...
    @property
    def K(self) -> npt.NDArray[np.float64]: ...
    @property
    def pose(self) -> npt.NDArray[np.float64]: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def _repr_png_(self) -> Optional[bytes]: ...

class Renderer:
    """A headless renderer on its own thread (EGL; Mesa's software device by default)."""

    def __init__(
        self,
        device: str = "software",
        *,
        cache: Union[str, "PathLike[str]", bool, None] = None,
    ) -> None: ...
    @property
    def device(self) -> str: ...
    def render(
        self,
        scene: Scene,
        camera: Optional[Camera] = None,
        *,
        width: Optional[int] = None,
        height: Optional[int] = None,
        outputs: Sequence[str] = ("color",),
        depth: str = "z",
        normal_space: str = "world",
        time: float = 0.0,
    ) -> Output: ...
    def close(self) -> None: ...
    def __enter__(self) -> "Renderer": ...
    def __exit__(self, *_args: Any) -> None: ...
