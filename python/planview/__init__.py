"""planview: Monocular Plan Views.

Turns monocular 3D object estimates into an overhead image with one channel per
object class, as in "Monocular Plan View Networks for Autonomous Driving"
(Wang, Devin, Cai, Kraehenbuehl, Darrell). The geometry and the rasterizer are
header-only C++ (include/planview/); this package binds them.
"""

from . import av2, kitti, nuscenes, pictures
from ._core import (
    Camera,
    PlanGrid,
    __version__,
    angle_difference,
    box_contains,
    box_corners,
    boxes_from_detections,
    compose_yaw,
    local_yaw,
    max_pixels_per_channel,
    render,
    render_batch,
    render_front_depth,
    render_history,
    render_polygons,
    render_polylines,
    set_simd_backend,
    simd_backend,
    simd_backends,
    wrap_angle,
    yaw_from_kitti,
    yaw_to_kitti,
)
from ._paths import cmake_dir, include_dir
from .headings import (
    ego_points_from_forward,
    ego_pose_from_heading,
    heading_from_quaternion,
    heading_from_yaw,
    yaw_from_heading,
)
from .pictures import colorize, save_png, side_by_side
from .spec import Layer, PlanView
from .views import ego_box, rotate_boxes, rotate_points, world_points_to_ego, world_to_ego

__all__ = [
    "Camera",
    "Layer",
    "PlanGrid",
    "PlanView",
    "__version__",
    "angle_difference",
    "av2",
    "box_contains",
    "box_corners",
    "boxes_from_detections",
    "cmake_dir",
    "colorize",
    "compose_yaw",
    "ego_box",
    "ego_points_from_forward",
    "ego_pose_from_heading",
    "heading_from_quaternion",
    "heading_from_yaw",
    "include_dir",
    "kitti",
    "local_yaw",
    "pictures",
    "max_pixels_per_channel",
    "nuscenes",
    "render",
    "render_batch",
    "render_front_depth",
    "render_history",
    "render_polygons",
    "render_polylines",
    "rotate_boxes",
    "rotate_points",
    "save_png",
    "set_simd_backend",
    "side_by_side",
    "simd_backend",
    "simd_backends",
    "world_points_to_ego",
    "world_to_ego",
    "wrap_angle",
    "yaw_from_heading",
    "yaw_from_kitti",
    "yaw_to_kitti",
]
