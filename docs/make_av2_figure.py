"""The "Real logs" picture: one Argoverse 2 frame in the direction-of-travel view and north up.

    python docs/make_av2_figure.py     # writes docs/figures/av2.png

Frame 60 of the sensor-dataset log in tests/data/av2/ (real annotated cuboids, the ego heading
south-east), read with planview.av2.read_sensor_log and drawn by planview.av2.spec in coverage mode
(float32, 512 x 512 px over 64 m x 64 m centred on the ego), colorized by channel name: drivable area,
crosswalks, lane boundaries and the fading history under the vehicles, pedestrians and cyclists and
the ego (red).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from planview import av2

ROOT = Path(__file__).resolve().parents[1]
LOG = ROOT / "tests" / "data" / "av2" / "sensor" / "val" / "7fab2350-7eaf-3b7e-a39d-6937a4c1bede"
OUT = ROOT / "docs" / "figures" / "av2.png"


def figure() -> np.ndarray:
    """The two views side by side, a 16 px white gap between them, as an (H, W, 3) uint8 image."""
    sample = av2.read_sensor_log(LOG).sample(60)
    pictures = []
    for view in ("travel", "north"):
        spec = av2.spec(mode="coverage", dtype=np.float32, view=view)
        pictures.append(spec.colorize(spec(sample)))
    gap = np.full((pictures[0].shape[0], 16, 3), 255, np.uint8)
    return np.concatenate([pictures[0], gap, pictures[1]], axis=1)


def main() -> None:
    import planview as pv

    pv.save_png(OUT, figure())
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
