"""The README's KITTI figure: a shipped frame's front-view object depth map beside its plan view.

    python docs/make_kitti_figure.py            # writes docs/figures/kitti_fvd_plan.png

Frame 000001 of tests/data/kitti (a truck at 69 m, a car, a cyclist): the FVD baseline input
(each labelled 2D box filled with its depth, nearest wins; brighter is nearer) on KITTI's 1242 x 375
image, and the plan view made the paper's monocular way (2D box centre, depth, alpha) on the
512 x 512 grid over 64 m x 64 m, cyclists drawn as pedestrians (the truck lies beyond the paper's
64 m range).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import planview as pv
from planview import kitti

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "kitti" / "training"
FRAME = "000001"
IMAGE_SIZE = (375, 1242)  # KITTI's image_2 (H, W)
MAX_DEPTH = 100.0


def main() -> None:
    """Render the figure and write it to docs/figures/kitti_fvd_plan.png."""
    labels = kitti.read_labels(DATA / "label_2" / f"{FRAME}.txt")
    calib = kitti.read_calib(DATA / "calib" / "000005.txt")  # the one calib file shipped (same drive rig)
    boxes2d = np.stack([labels[k] for k in ("left", "top", "right", "bottom")], axis=1)
    depth = pv.render_front_depth(boxes2d, labels["z"], size=IMAGE_SIZE, background=np.inf)
    grey = np.where(np.isfinite(depth), 60 + 195 * (1 - np.minimum(depth, MAX_DEPTH) / MAX_DEPTH), 24)
    front = np.repeat(np.rint(grey).astype(np.uint8)[..., None], 3, axis=2)
    boxes, classes, _ = kitti.to_boxes(
        labels, calib, "monocular", class_map={**kitti.DEFAULT_CLASS_MAP, "Cyclist": 1}
    )
    ego = np.array([[0.0, 2.25, 0.0, 4.5, 1.9]])
    plan = pv.render(np.concatenate([boxes, ego]), np.append(classes, 2), pv.PlanGrid(), 3)
    out = ROOT / "docs" / "figures" / "kitti_fvd_plan.png"
    pv.save_png(out, pv.side_by_side(front, pv.colorize(plan)))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
