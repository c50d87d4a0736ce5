# SPDX-License-Identifier: BSD-3-Clause
# Type stubs of the lrpnoise package (the compiled lrpnoise._lrpnoise); docs/python.md.
import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]

class Model:
    """A spectral model of an example texture (a .lrp file); immutable, shared between threads."""

    @staticmethod
    def read(path: PathLike) -> "Model": ...
    def write(self, path: PathLike) -> None: ...
    def info(self) -> Dict[str, Any]: ...
    @property
    def channels(self) -> Tuple[str, ...]: ...
    @property
    def palette(self) -> npt.NDArray[np.float32]: ...
    @property
    def seed(self) -> int: ...
    @property
    def identity(self) -> str: ...
    def channel_names(self, aov: Union[str, Sequence[str]] = ()) -> List[str]: ...
    def render(
        self,
        width: int,
        height: int,
        *,
        origin: Tuple[float, float] = (0, 0),
        scale: float = 1.0,
        seed: Optional[int] = None,
        layer: str = "all",
        turbulence: float = 0.0,
        filter: str = "box",
        threads: int = 0,
        aov: Union[str, Sequence[str]] = (),
        bump_scale: float = 1.0,
    ) -> npt.NDArray[np.float32]: ...
    @overload
    def sample(
        self,
        points: npt.ArrayLike,
        footprints: Optional[npt.ArrayLike] = None,
        gradient: Literal[False] = False,
        *,
        seed: Optional[int] = None,
        layer: str = "all",
        turbulence: float = 0.0,
        threads: int = 0,
    ) -> npt.NDArray[np.float32]: ...
    @overload
    def sample(
        self,
        points: npt.ArrayLike,
        footprints: Optional[npt.ArrayLike],
        gradient: Literal[True],
        *,
        seed: Optional[int] = None,
        layer: str = "all",
        turbulence: float = 0.0,
        threads: int = 0,
    ) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...
    def trace_channel_names(self, aov: Union[str, Sequence[str]] = ()) -> List[str]: ...
    def trace(
        self,
        width: int,
        height: int,
        mesh: Optional[PathLike] = None,
        *,
        frame: int = 1,
        shape: str = "sphere",
        spp: int = 16,
        threads: int = 0,
        seed: Optional[int] = None,
        mapping: str = "uv",
        texture_scale: float = 0,
        filter: str = "box",
        bump: float = 0,
        projection: str = "perspective",
        camera_distance: float = 0,
        fov: float = 30,
        elevation: float = 20,
        azimuth: float = 30,
        ortho_height: float = 0,
        turntable: int = 0,
        orbit: str = "object",
        material: str = "lambert",
        roughness: float = 0.4,
        light_intensity: float = 3,
        light_angle: float = 3,
        light_elevation: float = 45,
        light_azimuth: float = -40,
        environment: str = "sky",
        environment_intensity: float = 0.35,
        aov: Union[str, Sequence[str]] = (),
        out_colorspace: Optional[str] = None,
    ) -> npt.NDArray[np.float32]: ...
    def __repr__(self) -> str: ...

def analyze(
    image: Union[PathLike, npt.ArrayLike],
    *,
    cosines: int = 50,
    strata: int = 4,
    structure: float | str = "auto",
    colors: int = 5,
    grey: bool = False,
    in_colorspace: Optional[str] = None,
    seed: int = 0,
    histogram: Union[bool, Literal["auto"]] = "auto",
    max_kb: float = 256.0,
) -> Model: ...
def pixel_footprint(scale_x: float, scale_y: Optional[float] = None) -> Tuple[float, float]: ...
def ocio_config() -> str: ...
def isa() -> str: ...
