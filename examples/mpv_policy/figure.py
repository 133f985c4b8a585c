"""A picture of training frames: the front camera (640 x 352, the paper's size) beside the frame's MPV
from noisy estimates, direction of travel and north up, with the expert's action in the file's log.

    python -m examples.mpv_policy.figure [--out docs/figures/mpv_policy_frames.png]
"""

from __future__ import annotations

import argparse

import numpy as np
import planview as pv

from .camera_view import front_camera, render_front
from .data import mpv_spec
from .estimates import NOISY, estimate
from .scenes import ACTIONS, generate_episodes


def main(argv: list[str] | None = None) -> None:
    """Render three frames of the held-out episodes (seed 1) and save them one above the other."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="docs/figures/mpv_policy_frames.png")
    p.add_argument("--frames", type=int, nargs="+", default=[230, 141, 93])
    args = p.parse_args(argv)
    frames = generate_episodes(1, 40, 8)
    cam = front_camera(640, 352)
    rng = np.random.default_rng(0)
    rows = []
    for i in args.frames:
        f = frames[i]
        e = estimate(f.boxes, f.heights, f.classes, cam, 640, NOISY, rng)
        sample = {"boxes": e.boxes, "classes": e.classes, "ego_heading": f.ego_heading}
        plans = [pv.colorize(mpv_spec(view, 352, 24.0)(sample)) for view in ("travel", "north")]
        front = render_front(f.boxes, f.heights, f.classes, f.ego_canonical, 640, 352).transpose(1, 2, 0)
        gap = np.full((352, 8, 3), 255, np.uint8)
        rows.append(np.concatenate([front, gap, plans[0], gap, plans[1]], 1))
        print(
            f"frame {i}: route {f.route}, expert {ACTIONS[f.action]}, "
            f"{len(e.boxes)} of {len(f.boxes)} objects detected"
        )
    gap = np.full((8, rows[0].shape[1], 3), 255, np.uint8)
    pv.save_png(args.out, np.concatenate([r for row in rows for r in (row, gap)][:-1], 0))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
