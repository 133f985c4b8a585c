"""planview's compiled core: geometry and the plan-view rasterizer (C++, header-only)."""

# ruff: noqa: E501  (the docstrings are copied verbatim from bindings/*.cpp, line breaks included)

# Type stubs for the pybind11 extension module planview._core (bindings/*.cpp).
# Docstrings are copied from the bindings. The vectorized functions (wrap_angle,
# compose_yaw, Camera.plan_position, ...) return a Python float when every
# argument is a scalar (or a 0-d array) and a float64 ndarray otherwise; the
# overloads below say so for scalars and for everything else.

from typing import Any, ClassVar, Final, Literal, SupportsFloat, SupportsIndex, TypeVar, overload

import numpy as np
import numpy.typing as npt
from typing_extensions import TypeAlias

# A scalar argument of a vectorized function (converted to float64).
_Scalar: TypeAlias = float | np.floating[Any] | np.integer[Any] | np.bool_
# Anything numpy converts to a float64 array (scalars, sequences, arrays).
_Array: TypeAlias = npt.ArrayLike
# A float argument of a plain (non-vectorized) function or constructor.
_Float: TypeAlias = SupportsFloat | SupportsIndex
_F64Array: TypeAlias = npt.NDArray[np.float64]

_OutT = TypeVar("_OutT", bound=np.generic)

# The `dtype` values that render() accepts, by the element type they produce.
_UInt8DType: TypeAlias = type[np.uint8] | np.dtype[np.uint8] | Literal["uint8", "u1", "B"]
_BoolDType: TypeAlias = type[bool] | type[np.bool_] | np.dtype[np.bool_] | Literal["bool", "?", "b1"]
_Float32DType: TypeAlias = type[np.float32] | np.dtype[np.float32] | Literal["float32", "f4", "f"]
_Float64DType: TypeAlias = type[np.float64] | np.dtype[np.float64] | Literal["float64", "f8", "d"]
# render()'s mode and combine keywords.
_Mode: TypeAlias = Literal["binary", "coverage"]
_Combine: TypeAlias = Literal["sum", "max", "overwrite"]
# The layers' combine keyword (coverage mode).
_LayerCombine: TypeAlias = Literal["sum", "max"]
# An ego pose (x, y, psi) in a world frame: a tuple, list or (3,) array of numbers.
_Pose: TypeAlias = tuple[_Float, _Float, _Float] | _Array

class _pybind11_type(type):
    """The metaclass of pybind11 classes (pybind11_builtins.pybind11_type at runtime)."""

__version__: str
max_pixels_per_channel: Final[int]
"""Largest number of pixels in one channel (H * W), 2**31 - 1."""

# --- angles.hpp ---------------------------------------------------------------

@overload
def wrap_angle(angle: _Scalar) -> float:
    """Wrap angles (radians) to [0, 2*pi). Scalars or arrays; NaN stays NaN."""

@overload
def wrap_angle(angle: _Array) -> _F64Array: ...
@overload
def angle_difference(a: _Scalar, b: _Scalar) -> float:
    """The shortest signed angle from b to a, in (-pi, pi]. Broadcasts."""

@overload
def angle_difference(a: _Array, b: _Array) -> _F64Array: ...
@overload
def compose_yaw(theta_l: _Scalar, x: _Scalar, f: _Scalar) -> float:
    """The paper's global yaw wrap(theta_l - atan2(x, f)) from the local yaw theta_l of an object whose
    2D box centre lies x pixels right of the principal point, focal length f > 0 (pixels). Broadcasts.
    Raises ValueError if f <= 0."""

@overload
def compose_yaw(theta_l: _Array, x: _Array, f: _Array) -> _F64Array: ...
@overload
def local_yaw(theta: _Scalar, x: _Scalar, f: _Scalar) -> float:
    """Inverse of compose_yaw: the local yaw wrap(theta + atan2(x, f)). Broadcasts. Raises ValueError if f <= 0."""

@overload
def local_yaw(theta: _Array, x: _Array, f: _Array) -> _F64Array: ...
@overload
def yaw_from_kitti(angle: _Scalar) -> float:
    """Plan-view yaw (or local yaw) from a KITTI rotation_y (or alpha): wrap(-angle - pi/2), in [0, 2*pi)."""

@overload
def yaw_from_kitti(angle: _Array) -> _F64Array: ...
@overload
def yaw_to_kitti(yaw: _Scalar) -> float:
    """KITTI rotation_y (or alpha) from a plan-view yaw (or local yaw), in [-pi, pi)."""

@overload
def yaw_to_kitti(yaw: _Array) -> _F64Array: ...

# --- camera.hpp ---------------------------------------------------------------

class Camera(metaclass=_pybind11_type):
    """Pinhole intrinsics: focal length f > 0 and principal point (cx, cy), in pixels.
    Camera frame as in KITTI: x right, y down, z forward."""

    __hash__: ClassVar[None]  # type: ignore[assignment]

    def __init__(self, f: _Float, cx: _Float, cy: _Float) -> None:
        """A camera with focal length f (> 0) and principal point (cx, cy). Raises ValueError for f <= 0."""

    @staticmethod
    def from_fov(width: _Float, hfov_deg: _Float, height: _Float | None = None) -> Camera:
        """A camera for an image `width` pixels wide with horizontal field of view hfov_deg (degrees):
        f = (width/2) / tan(hfov/2), cx = width/2, cy = height/2 (0 when height is None)."""

    @property
    def f(self) -> float:
        """Focal length, pixels."""

    @property
    def cx(self) -> float:
        """Principal point column, pixels."""

    @property
    def cy(self) -> float:
        """Principal point row, pixels."""

    @overload
    def horizontal_offset(self, u: _Scalar) -> float:
        """The horizontal offset x = u - cx of image columns u. Broadcasts."""

    @overload
    def horizontal_offset(self, u: _Array) -> _F64Array: ...
    @overload
    def plan_position(self, u: _Scalar, depth: _Scalar) -> tuple[float, float]:
        """The paper's plan position (X, Y) = (depth (u - cx) / f, depth) of objects at image column u.
        Broadcasts; returns a tuple (X, Y)."""

    @overload
    def plan_position(self, u: _Array, depth: _Array) -> tuple[_F64Array, _F64Array]: ...
    @overload
    def image_column(self, X: _Scalar, Y: _Scalar) -> float:
        """Inverse of plan_position: the image column cx + f X / Y, Y > 0. Broadcasts."""

    @overload
    def image_column(self, X: _Array, Y: _Array) -> _F64Array: ...
    def __eq__(self, other: object) -> bool: ...
    def __repr__(self) -> str: ...
    def __getstate__(self) -> tuple[float, float, float]: ...
    def __setstate__(self, state: tuple[float, float, float], /) -> None: ...

# --- box.hpp ------------------------------------------------------------------

def boxes_from_detections(
    camera: Camera, u: _Array, depth: _Array, local_yaw: _Array, length: _Array, width: _Array
) -> _F64Array:
    """The paper's plan-view boxes from monocular detections: 2D box centre column u (pixels), depth (m, > 0),
    local yaw theta_l (radians), length and width (m, > 0), broadcast together and flattened.
    Returns an (N, 5) float64 array of (x, y, yaw, length, width) with x, y = camera.plan_position(u, depth)
    and yaw = compose_yaw(local_yaw, u - cx, f)."""

def box_corners(boxes: _Array) -> _F64Array:
    """Corners of boxes (..., 5) as (..., 4, 2): [x, y] + R(yaw) [+-width/2, +-length/2], counter-clockwise
    seen from above: front-right, front-left, rear-left, rear-right."""

def box_contains(boxes: _Array, points: _Array) -> npt.NDArray[np.bool_]:
    """Closed containment test: an (N, M) bool array, True where point j of points (M, 2) lies inside or on box i."""

# --- grid.hpp -----------------------------------------------------------------

class PlanGrid(metaclass=_pybind11_type):
    """A plan-view raster: size = (H, W) pixels over X in x_range = [x0, x1), Y in y_range = [y0, y1)
    (metres). Row 0 is the far edge (Y = y1), column 0 the left edge (X = x0). The default is the
    paper's 512 x 512 px over X in [-32, 32), Y in [0, 64): the ego at the bottom centre.
    ego_heading (radians, counter-clockwise) turns ego-frame inputs about the ego (0, 0) into the
    grid before drawing, in every renderer: the ego's heading gives the north-up view."""

    __hash__: ClassVar[None]  # type: ignore[assignment]

    def __init__(
        self,
        size: tuple[SupportsIndex, SupportsIndex] = (512, 512),
        x_range: tuple[_Float, _Float] = (-32.0, 32.0),
        y_range: tuple[_Float, _Float] = (0.0, 64.0),
        *,
        ego_heading: _Float = 0.0,
    ) -> None:
        """A grid of size (H, W) over x_range x y_range, inputs turned by ego_heading (radians,
        counter-clockwise; keyword only). Raises ValueError for sizes < 1, more than
        max_pixels_per_channel pixels, empty, inverted or non-finite ranges, pixels more than 1e6 times
        longer than wide, or a non-finite ego_heading."""

    @property
    def size(self) -> tuple[int, int]:
        """(H, W) in pixels."""

    @property
    def height(self) -> int:
        """H, rows."""

    @property
    def width(self) -> int:
        """W, columns."""

    @property
    def x_range(self) -> tuple[float, float]:
        """(x0, x1), metres."""

    @property
    def ego_heading(self) -> float:
        """Turn of ego-frame inputs into the grid, radians counter-clockwise (0: as given).
        x_range, y_range and the pixel maps are in the grid's (turned) frame."""

    @property
    def y_range(self) -> tuple[float, float]:
        """(y0, y1), metres."""

    @property
    def pixel_size(self) -> tuple[float, float]:
        """(metres per row, metres per column)."""

    def plan_to_pixel(self, xy: _Array) -> _F64Array:
        """Plan points (..., 2) of (X, Y) to continuous pixel coordinates (..., 2) of (row, col); pixel centres
        sit on integers, so np.floor(rc + 0.5) gives the pixel index."""

    def pixel_to_plan(self, rc: _Array) -> _F64Array:
        """Continuous pixel coordinates (..., 2) of (row, col) to plan points (..., 2) of (X, Y)."""

    @property
    def raster_from_plan(self) -> _F64Array:
        """(3, 3) affine matrix from homogeneous plan points (X, Y, 1) to image points
        (col, row, 1): OpenCV's (x, y) order, pixel centres on integers."""

    @property
    def plan_from_raster(self) -> _F64Array:
        """(3, 3) inverse of raster_from_plan: (col, row, 1) to (X, Y, 1)."""

    def __eq__(self, other: object) -> bool: ...
    def __repr__(self) -> str: ...
    def __getstate__(self) -> tuple[int, int, float, float, float, float]: ...
    def __setstate__(self, state: tuple[int, int, float, float, float, float], /) -> None: ...

# --- raster/ ------------------------------------------------------------------

@overload
def render(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: npt.DTypeLike | None = None,
    *,
    out: npt.NDArray[_OutT],
    mode: _Mode = "binary",
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[_OutT]:
    """Render plan-view boxes into a (num_classes, H, W) array, one channel per class.

    boxes: (N, 5) of (x, y, yaw, length, width) in metres and radians, finite, length and width > 0.
    classes: (N,) integer class ids in [0, num_classes) (int32 and int64 cross without a copy).
    grid: a PlanGrid. dtype: uint8 (the default in binary mode), bool, float32 (the default in
    coverage mode) or float64.
    out: optional C-contiguous writable array of shape (num_classes, H, W) and a supported dtype to
    render into (a torch tensor's .numpy() view works: zero copy); it is returned.

    mode='binary': a pixel is 1 when its centre lies inside a box of that class (edges: top-left
    rule); boxes of a class are OR-ed (every combine gives the OR).
    mode='coverage': a pixel holds the exact fraction of its area covered, in [0, 1] (float32,
    float64; uint8 holds round(255 * coverage); bool is rejected). The boxes of a class combine by
    combine='sum' (the default), min(1, sum of coverages), exact for boxes that do not overlap, or 'max'.
    values: optional (N,) per-box values (binary mode): box i writes values[i] instead of 1 on the
    same pixels, composited by combine='max' (the default; the background is 0, so values <= 0 never
    show) or 'overwrite' (the last box in input order wins). Values must fit the output dtype:
    integers in [0, 255] for uint8, 0 or 1 for bool, finite for float32 and float64.
    ego_pose: None (boxes in the ego frame), or (x, y, psi), the ego's pose in the world frame of
    the boxes: they are taken to the ego frame in C++ (as world_to_ego: centre R(-psi) (c - (x, y)),
    yaw - psi) and turned by grid.ego_heading, in one rigid motion, in every mode.

    render zeroes the output (out included) before drawing. The GIL is released while rendering.
    Bad input raises ValueError or TypeError naming the argument before anything is written."""

@overload
def render(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: npt.DTypeLike,
    out: npt.NDArray[_OutT],
    mode: _Mode = "binary",
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[_OutT]: ...
@overload
def render(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: None = None,
    out: None = None,
    mode: Literal["binary"] = "binary",
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[np.uint8]: ...
@overload
def render(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: None = None,
    out: None = None,
    *,
    mode: Literal["coverage"],
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[np.float32]: ...
@overload
def render(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: _UInt8DType,
    out: None = None,
    mode: _Mode = "binary",
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[np.uint8]: ...
@overload
def render(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: _BoolDType,
    out: None = None,
    mode: Literal["binary"] = "binary",
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[np.bool_]: ...
@overload
def render(  # type: ignore[overload-overlap]  # np.float32 and np.float64 are not @final
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: _Float32DType,
    out: None = None,
    mode: _Mode = "binary",
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[np.float32]: ...
@overload
def render(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: _Float64DType,
    out: None = None,
    mode: _Mode = "binary",
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[np.float64]: ...
@overload
def render(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: npt.DTypeLike | None = None,
    out: npt.NDArray[Any] | None = None,
    mode: _Mode = "binary",
    combine: _Combine | None = None,
    values: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[Any]: ...
@overload
def render_batch(
    boxes: _Array,
    classes: _Array,
    frame_index: _Array,
    batch_size: SupportsIndex,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: npt.DTypeLike | None = None,
    *,
    out: npt.NDArray[_OutT],
    threads: int = 0,
    mode: _Mode = "binary",
    combine: _Combine | None = None,
) -> npt.NDArray[_OutT]:
    """Render a batch of frames into a (batch_size, num_classes, H, W) array.

    boxes (N, 5) and classes (N,) as in render; frame_index (N,) integers in [0, batch_size) say which
    frame each box belongs to. Frame f equals render() of the boxes with frame_index == f (same mode
    and combine). threads: worker threads (0 = all cores), started per call with the GIL released.
    dtype, out, mode ('binary' or 'coverage') and combine ('sum' or 'max' in coverage mode) as in
    render; bad input raises ValueError or TypeError naming the argument before any write.
    render_batch zeroes the output (out included) before drawing."""

@overload
def render_batch(
    boxes: _Array,
    classes: _Array,
    frame_index: _Array,
    batch_size: SupportsIndex,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    dtype: npt.DTypeLike | None = None,
    out: npt.NDArray[Any] | None = None,
    threads: int = 0,
    mode: _Mode = "binary",
    combine: _Combine | None = None,
) -> npt.NDArray[Any]: ...
def simd_backend() -> Literal["scalar", "sse2", "avx2", "avx512", "neon"]:
    """The SIMD kernel in use: 'scalar', 'sse2', 'avx2', 'avx512' or 'neon'. By default the best this
    CPU supports, unless PLANVIEW_ISA (read at import) or set_simd_backend chose another. All give
    identical images."""

def simd_backends() -> list[str]:
    """The SIMD kernels this CPU supports, lowest first."""

def set_simd_backend(name: str) -> str:
    """Use the named SIMD kernel from now on (all threads) and return the previous one's name; for tests
    and benchmarks. Raises ValueError for an unknown or unsupported name."""

# --- metrics.hpp (planview.metrics) ------------------------------------------

def depth_errors(pred: _Array, gt: _Array) -> dict[str, float]:
    """Depth errors of Eigen et al. (2014) between predicted and ground-truth depths (arrays of one shape,
    every value finite and > 0; mask invalid ground truth first): a dict of floats
      abs_rel = mean |p - g| / g,  sq_rel = mean (p - g)**2 / g,  rmse = sqrt(mean (p - g)**2),
      rmse_log = sqrt(mean (ln p - ln g)**2),  a1, a2, a3 = the fraction with
      max(p / g, g / p) < 1.25, 1.25**2, 1.25**3.
    Raises ValueError or TypeError naming the argument for empty, mismatched, non-numeric, NaN,
    infinite or non-positive input."""

def orientation_score(pred_yaw: _Array, gt_yaw: _Array) -> float:
    """KITTI's orientation score of predicted against ground-truth yaws (radians, arrays of one shape):
    mean (1 + cos(pred_yaw - gt_yaw)) / 2, in [0, 1]. Raises ValueError or TypeError naming the
    argument for empty, mismatched, non-numeric, NaN or infinite input."""

def dimension_score(pred_lwh: _Array, gt_lwh: _Array) -> float:
    """Dimension score of predicted against ground-truth box sizes, (N, 3) arrays of (length, width,
    height) > 0: mean min(V_pred / V_gt, V_gt / V_pred) with V = l * w * h, in (0, 1]. Raises
    ValueError or TypeError naming the argument for empty, mismatched, non-numeric, NaN, infinite or
    non-positive input."""

def perplexity(logits: _Array, targets: _Array) -> float:
    """The paper's off-policy measure: the mean negative log-likelihood, in nats, of targets (N,) integers
    in [0, K) under softmax(logits) for logits (N, K), computed stably with log-sum-exp. This is the
    cross-entropy; the textbook perplexity is its exponential, math.exp(perplexity(logits, targets)).
    Raises ValueError or TypeError naming the argument for empty, mismatched, non-numeric, NaN or
    infinite logits, non-integer targets or targets outside [0, K)."""

# --- raster/front_depth.hpp ---------------------------------------------------

def render_front_depth(
    boxes2d: _Array,
    depths: _Array,
    size: tuple[SupportsIndex, SupportsIndex],
    background: _Float = 0.0,
    out: npt.NDArray[np.float32] | None = None,
) -> npt.NDArray[np.float32]:
    """The front-view object depth map (the paper's FVD baseline) as an (H, W) float32 array.

    boxes2d: (N, 4) image boxes (u0, v0, u1, v1) in pixels, u the column and v the row, no NaN
    (infinities are clipped). depths: (N,) finite depths > 0. size: (H, W).
    background: the value of pixels no box covers. out: optional C-contiguous writable float32
    array of shape (H, W) to render into; it is returned.

    Box i covers the pixels whose centre (c + 0.5, r + 0.5) lies in [u0, u1) x [v0, v1), clipped to
    the image; a box with u1 <= u0 or v1 <= v0 covers nothing. Where boxes overlap the smallest
    depth wins. The GIL is released while rendering. Bad input raises ValueError or TypeError
    naming the argument before anything is written."""

# --- raster/polygon.hpp, raster/polyline.hpp (bindings/layers.cpp) -----------

def render_polygons(
    polygons: _Array,
    channels: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    value: _Float = 1.0,
    out: npt.NDArray[Any] | None = None,
    dtype: npt.DTypeLike | None = None,
    mode: _Mode = "binary",
    combine: _LayerCombine = "sum",
    offsets: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[Any]:
    """Fill simple polygons (map layers: road areas, crosswalks) into a (num_classes, H, W) array.

    polygons: a list of P (M_i, 2) arrays of plan (X, Y) vertices in metres; or, with offsets, one
    flat (M, 2) array of all vertices (no per-polygon Python objects), polygon i being rows
    offsets[i] .. offsets[i + 1] - 1. Convex or concave, either orientation, implicitly closed
    (repeating the first vertex is harmless), finite.
    offsets: None, or a (P + 1,) integer array: offsets[0] == 0, non-decreasing, offsets[-1] == M.
    channels: (P,) integer channel ids in [0, num_classes), or one integer for every polygon.
    grid: a PlanGrid.
    value: the number drawn (default 1); uint8 stores round(value), which must lie in [0, 255],
    bool stores value != 0. dtype: uint8 (the default in binary mode), bool, float32 (the
    default in coverage mode) or float64.
    out: optional C-contiguous writable (num_classes, H, W) array of a supported dtype. It is
    drawn into, NOT zeroed, so layers compose with render()'s output; it is returned. Without
    out a zeroed array is created.
    ego_pose: None (vertices in the ego frame), or (x, y, psi), the ego's pose in the world frame
    of the vertices: they are taken to the ego frame, p -> R(-psi) (p - (x, y)) (as
    world_points_to_ego), and turned by grid.ego_heading, in one rigid motion in C++.

    A pixel is drawn when its centre lies inside the polygon; a centre exactly on an edge follows
    the top-left rule (left and top edges in, right and bottom edges out), as for boxes.
    Polygons with fewer than 3 vertices or no area draw nothing. Pixels are composited by max:
    pixel = max(pixel, value), whatever combine says (it is still checked).
    mode='coverage': a the exact fraction of the pixel's area inside the polygon (float32,
    float64; uint8 stores round(255 * value * a), value in [0, 1]; bool is rejected), composited
    by combine='sum' (the default): pixel = min(1, pixel + value * a) (uint8:
    min(255, pixel + round(255 * value * a))), exact for polygons that tile without overlapping,
    so polygons sharing an edge inside a pixel give the union's coverage there; it never lowers a
    pixel (one already above 1 keeps its value). combine='max': pixel = max(pixel, value * a).

    The GIL is released while drawing. Bad input raises ValueError or
    TypeError naming the argument before anything is written."""

def render_polylines(
    polylines: _Array,
    channels: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    thickness: _Array,
    values: _Array | None = None,
    out: npt.NDArray[Any] | None = None,
    dtype: npt.DTypeLike | None = None,
    mode: _Mode = "binary",
    combine: _LayerCombine = "sum",
    offsets: _Array | None = None,
    ego_pose: _Pose | None = None,
) -> npt.NDArray[Any]:
    """Draw polylines of a given thickness (map layers: lane lines) into a (num_classes, H, W) array.

    polylines: a list of P (M_i, 2) arrays of plan (X, Y) vertices in metres, finite; or, with
    offsets, one flat (M, 2) array of all vertices, polyline i being rows offsets[i] ..
    offsets[i + 1] - 1 (offsets as for render_polygons).
    channels: (P,) integer channel ids in [0, num_classes), or one integer for every polyline.
    grid: a PlanGrid.
    thickness: the line width in metres, > 0: one number, or (P,) one per polyline.
    values: None (every polyline drawn with 1), a list of P (M_i,) arrays, or with offsets one flat
    (M,) array: one value per vertex, segment j of polyline i getting the larger of its two
    vertices' values. uint8 stores round(value), which must lie in [0, 255] ([0, 1] in coverage
    mode); bool stores value != 0.
    dtype: uint8 (the default without values in binary mode), bool, float32 (the default with
    values or in coverage mode) or float64. out: optional C-contiguous writable (num_classes, H, W)
    array of a supported dtype. It is drawn into, NOT zeroed, so layers compose with render()'s
    output; it is returned. Without out a zeroed array is created.
    ego_pose: None, or the ego's world pose (x, y, psi), as for render_polygons.

    A polyline is the union of its segments' rectangles with square caps: segment (p, q) is the
    box of width thickness around the segment extended by thickness / 2 beyond p and q, which
    closes every joint. A pixel is drawn when its centre lies in one (top-left rule on edges).
    Zero-length segments are skipped; a polyline of a single point (or all points equal) draws
    an axis-aligned square of side thickness. Pixels are composited by max, whatever combine says.
    mode='coverage': within one polyline a pixel takes b, the largest of value * a over its
    segments (a the exact fraction of the pixel's area inside that segment's rectangle: at a
    joint the larger of two overlapping coverages, never their sum), and b is composited by
    combine='sum' (the default): pixel = min(1, pixel + b) (uint8: min(255, pixel + round(255 b))),
    so different polylines add, saturating; or combine='max': pixel = max(pixel, b). dtypes as
    for render_polygons.

    The GIL is released while drawing. Bad input raises ValueError or TypeError naming the
    argument before anything is written."""

def render_history(
    poses: _Array,
    grid: PlanGrid,
    channel: SupportsIndex,
    num_classes: SupportsIndex,
    thickness: _Float,
    fade: bool | np.bool_ = True,
    out: npt.NDArray[Any] | None = None,
    mode: _Mode = "binary",
    ego_pose: _Pose | None = None,
) -> npt.NDArray[Any]:
    """Draw the ego's history, past poses as a polyline, into channel `channel` of a
    (num_classes, H, W) array.

    poses: (T, 2) of plan (X, Y) or (T, 3) of (X, Y, yaw) (yaw is ignored), in the ego frame, or
    in the world frame when ego_pose (x, y, psi) is given (taken to the ego frame in C++, as for
    render_polygons); turned by grid.ego_heading; oldest first, newest last, finite. grid: a
    PlanGrid. channel: in [0, num_classes). thickness: the line width in metres, > 0.
    fade=True: pose i of T gets the value (i + 1) / T, 1 at the newest decreasing linearly to
    1 / T at the oldest, and segment i (poses i, i + 1) the value of its newer pose, (i + 2) / T;
    a single pose draws a square with value 1. fade=False draws every segment with 1.
    out: optional C-contiguous writable (num_classes, H, W) array (float32 or float64 when fading
    in binary mode; uint8 and bool only with fade=False). It is drawn into, NOT zeroed, by max;
    it is returned. Without out a zeroed float32 array is created.

    The line is drawn as render_polylines draws one: square caps, centre rule, top-left rule;
    mode='coverage' as there, composited by max (uint8 then stores round(255 * value * coverage),
    fading included). The GIL is released while drawing. Bad input raises ValueError or
    TypeError naming the argument before anything is written."""

def render_soft(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    softness: SupportsFloat,
    dtype: npt.DTypeLike | None = None,
) -> npt.NDArray[np.floating[Any]]:
    """Soft (sigmoid-edged) render of boxes into a (num_classes, H, W) float32 or float64 array.

    A box's value at a pixel centre is the product of sigmoid(d_k / softness) over its four edges, d_k
    the signed distance (metres, positive inside) to edge line k; boxes of a class add, saturating at 1.
    Pixels farther than 16 * softness outside an edge line get nothing (their value is < 1.2e-7).
    softness must be finite and > 0. The GIL is released."""

def render_grad(
    boxes: _Array,
    classes: _Array,
    grid: PlanGrid,
    num_classes: SupportsIndex,
    grad_out: _Array,
    softness: SupportsFloat = 0.0,
) -> npt.NDArray[np.float64]:
    """The (N, 5) float64 gradient dL/d(x, y, yaw, length, width) of L = sum(grad_out * image).

    image is render(mode='coverage') for softness 0 (exact boundary integrals along the edges) or
    render_soft(softness) for softness > 0; grad_out has shape (num_classes, H, W), any real dtype (a
    C-contiguous float32 array is read in place, others are converted to float64). The gradient is that
    of the saturated per-class sum min(1, S) of the boxes' values: pixels with S > 1 pass none.
    The GIL is released."""
