"""Regenerate the README's figures in docs/figures/ (run from anywhere: ``python docs/make_figures.py``).

* conventions.png: the camera and plan-view frames, the grid and its pixel indexing,
  a box's corners and yaw, and the monocular geometry of compose_yaw.
* demo.png: the output of ``planview demo``.

Needs an installed planview (``pip install .``) and matplotlib. The PNGs are
written as 8-bit palette images so that they stay small in git.
"""

from __future__ import annotations

import argparse
import contextlib
import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import planview as pv  # noqa: E402
from matplotlib.patches import Arc, FancyArrowPatch, Polygon, Rectangle  # noqa: E402
from planview import cli  # noqa: E402

OUT_DIR = Path(__file__).resolve().parent / "figures"

BLUE = "#2060c0"
GREEN = "#28a040"
RED = "#d03030"
ORANGE = "#e08000"
GREY = "#808080"
PURPLE = "#8040a0"


def _yaw_dir(yaw: float) -> np.ndarray:
    """Unit heading of a plan-view yaw (counter-clockwise from +Y): R(yaw) [0, 1]."""
    return np.array([-np.sin(yaw), np.cos(yaw)])


def _deg_of_yaw(yaw: float) -> float:
    """matplotlib angle (degrees counter-clockwise from +X) of a plan-view yaw."""
    return 90.0 + np.degrees(yaw)


def _arrow(ax, p, q, color="k", lw=1.6, style="-|>", ms=12, **kw):
    ax.add_patch(
        FancyArrowPatch(
            p, q, arrowstyle=style, mutation_scale=ms, color=color, lw=lw, shrinkA=0, shrinkB=0, **kw
        )
    )


def _yaw_arc(ax, centre, radius, yaw_from, yaw_to, color, label, label_r=1.25, fontsize=10):
    """A counter-clockwise arc from plan yaw yaw_from to yaw_to (radians), with an arrowhead."""
    a0, a1 = _deg_of_yaw(yaw_from), _deg_of_yaw(yaw_to)
    if a1 < a0:
        a0, a1 = a1, a0
        head_at = a0
    else:
        head_at = a1
    ax.add_patch(Arc(centre, 2 * radius, 2 * radius, theta1=a0, theta2=a1, color=color, lw=1.5))
    t = np.radians(head_at)
    tip = np.asarray(centre) + radius * np.array([np.cos(t), np.sin(t)])
    sgn = 1.0 if head_at == a1 else -1.0
    tangent = sgn * np.array([-np.sin(t), np.cos(t)])
    _arrow(ax, tip - 0.01 * tangent, tip, color, lw=1.2, ms=9)
    mid = np.radians(0.5 * (a0 + a1))
    ax.text(
        centre[0] + label_r * radius * np.cos(mid),
        centre[1] + label_r * radius * np.sin(mid),
        label,
        color=color,
        ha="center",
        va="center",
        fontsize=fontsize,
    )


def _panel_camera(ax):
    """(a) KITTI's camera frame seen from above and rotation_y."""
    ax.set_title("(a) camera frame (KITTI), seen from above", fontsize=11, loc="left")
    # Camera body and field of view.
    ax.add_patch(
        Polygon(
            [[-0.35, -0.25], [0.35, -0.25], [0.35, 0.2], [-0.35, 0.2]],
            closed=True,
            fc="#dddddd",
            ec="k",
            lw=1,
        )
    )
    for s in (-1, 1):
        ax.plot([0, s * 3.2], [0, 4.6], color=GREY, lw=0.8, ls=":")
    _arrow(ax, (0, 0), (2.2, 0), "k")
    _arrow(ax, (0, 0), (0, 2.2), "k")
    ax.text(2.3, 0, "x (right)", va="center", fontsize=11)
    ax.text(0.1, 2.3, "z (forward, optical axis)", ha="left", fontsize=11)
    # y points down, i.e. into the page when seen from above.
    ax.add_patch(plt.Circle((0, 0), 0.16, fc="white", ec="k", lw=1.2, zorder=5))
    ax.plot([-0.11, 0.11], [-0.11, 0.11], "k", lw=1.2, zorder=6)
    ax.plot([-0.11, 0.11], [0.11, -0.11], "k", lw=1.2, zorder=6)
    ax.text(-0.3, -0.5, "y (down: into the page)", ha="left", va="top", fontsize=10)

    # An object heading at plan yaw 50 deg; KITTI's rotation_y turns about y (down),
    # i.e. clockwise seen from above, with 0 along +x.
    yaw = np.radians(50.0)
    ry = pv.yaw_to_kitti(yaw)
    c = np.array([0.0, 3.6])
    corners = pv.box_corners([c[0], c[1], yaw, 1.6, 0.8])
    ax.add_patch(Polygon(corners, closed=True, fc="#cfe8d4", ec=GREEN, lw=1.5))
    h = _yaw_dir(yaw)
    _arrow(ax, c, c + 1.4 * h, GREEN)
    ax.plot([c[0], c[0] + 1.5], [c[1], c[1]], color=GREY, lw=1, ls="--")
    # rotation_y is measured clockwise from +x; draw its arc (here negative: counter-clockwise).
    a_to = -np.degrees(ry)  # matplotlib angle of the heading
    ax.add_patch(Arc(c, 1.6, 1.6, theta1=0, theta2=a_to, color=PURPLE, lw=1.5))
    t = np.radians(a_to)
    tip = c + 0.8 * np.array([np.cos(t), np.sin(t)])
    _arrow(ax, tip - 0.01 * np.array([-np.sin(t), np.cos(t)]), tip, PURPLE, lw=1.2, ms=9)
    ax.text(c[0] + 0.95, c[1] + 0.75, f"rotation_y = {np.degrees(ry):.0f}°", color=PURPLE, fontsize=10)
    ax.text(
        -3.3,
        5.55,
        "rotation_y and alpha: about y (down), i.e. clockwise\n"
        "seen from above; 0 heads along +x.\n"
        "plan yaw = wrap(−rotation_y − π/2)   (here 50°)\n"
        "local yaw θ_l = wrap(−alpha − π/2)",
        fontsize=9.5,
        va="top",
        ha="left",
        bbox=dict(fc="white", ec="#bbbbbb", boxstyle="round,pad=0.3"),
    )
    ax.set_xlim(-3.4, 3.6)
    ax.set_ylim(-1.2, 5.8)


def _panel_grid(ax):
    """(b) the plan-view frame and the grid, with a box rendered by planview itself."""
    ax.set_title("(b) plan-view frame and grid", fontsize=11, loc="left")
    H, W = 12, 16
    x0, x1, y0, y1 = -4.0, 4.0, 0.0, 6.0
    grid = pv.PlanGrid(size=(H, W), x_range=(x0, x1), y_range=(y0, y1))
    sx, sy = (x1 - x0) / W, (y1 - y0) / H
    box = np.array([[0.9, 3.4, np.radians(30.0), 3.2, 1.6]])
    ego = np.array([[0.0, 0.9, 0.0, 1.8, 0.9]])
    img = pv.render(np.concatenate([box, ego]), [0, 1], grid, 2)
    # Covered pixels (centre inside the box) shaded.
    for r in range(H):
        for c in range(W):
            X0, Y1 = x0 + c * sx, y1 - r * sy
            if img[0, r, c]:
                ax.add_patch(Rectangle((X0, Y1 - sy), sx, sy, fc="#b8e0c0", ec="none"))
            if img[1, r, c]:
                ax.add_patch(Rectangle((X0, Y1 - sy), sx, sy, fc="#f3c0c0", ec="none"))
    for c in range(W + 1):
        ax.plot([x0 + c * sx] * 2, [y0, y1], color="#c8c8c8", lw=0.6)
    for r in range(H + 1):
        ax.plot([x0, x1], [y0 + r * sy] * 2, color="#c8c8c8", lw=0.6)
    centres = grid.pixel_to_plan(np.stack(np.meshgrid(np.arange(H), np.arange(W), indexing="ij"), -1))
    ax.plot(centres[..., 0].ravel(), centres[..., 1].ravel(), ".", color="#999999", ms=1.8)
    ax.add_patch(Polygon(pv.box_corners(box[0]), closed=True, fill=False, ec=GREEN, lw=1.6))
    ax.add_patch(Polygon(pv.box_corners(ego[0]), closed=True, fill=False, ec=RED, lw=1.6))
    ax.text(0.75, 0.9, "ego", color=RED, fontsize=9, va="center")
    # Frame axes at the ego.
    _arrow(ax, (0, 0), (1.6, 0), "k", lw=1.4)
    _arrow(ax, (0, 0), (0, 1.9), "k", lw=1.4)
    ax.text(1.65, -0.05, "X (right)", fontsize=9.5, va="top")
    ax.text(-0.25, 1.75, "Y (forward)", fontsize=9.5, ha="right", va="center")
    # One highlighted pixel with its index.
    r, c = 1, 2
    ax.add_patch(Rectangle((x0 + c * sx, y1 - (r + 1) * sy), sx, sy, fc="none", ec=BLUE, lw=1.8))
    px, py = grid.pixel_to_plan([r, c])
    ax.plot([px], [py], "o", color=BLUE, ms=3.5)
    ax.annotate(
        f"pixel (r, c) = ({r}, {c}), centre\nX = x0 + (c + ½)(x1 − x0)/W\nY = y1 − (r + ½)(y1 − y0)/H",
        (px, py),
        (x0 + 2.6, y1 + 0.25),
        fontsize=8.5,
        color=BLUE,
        va="bottom",
        arrowprops=dict(arrowstyle="-", color=BLUE, lw=0.8),
    )
    # Edge labels.
    ax.text(x0 - 0.1, y1 - 0.5 * sy, "row 0", ha="right", va="center", fontsize=9)
    ax.text(x0 - 0.1, y0 + 0.5 * sy, "row H−1", ha="right", va="center", fontsize=9)
    ax.text(x0 + 0.5 * sx, y0 - 0.12, "col 0", ha="center", va="top", fontsize=9)
    ax.text(x1 - 0.5 * sx, y0 - 0.12, "col W−1", ha="center", va="top", fontsize=9)
    ax.text(x0, y1 + 0.08, "Y = y1 (far edge)", ha="left", va="bottom", fontsize=8.5)
    ax.text(x0, y0 - 0.55, "X = x0", ha="center", va="top", fontsize=8.5)
    ax.text(x1, y0 - 0.55, "X = x1", ha="center", va="top", fontsize=8.5)
    ax.text(x1 + 0.12, y0, "Y = y0", ha="left", va="center", fontsize=8.5)
    ax.text(
        x1 + 0.12,
        y1 - 0.1,
        "H × W pixels over\n[x0, x1) × [y0, y1)\n\n"
        "shaded: pixels whose\ncentre lies in a box\n(top-left rule on\nedges; boxes of a\nclass OR-ed)",
        fontsize=8.5,
        va="top",
        ha="left",
    )
    ax.set_xlim(x0 - 1.2, x1 + 2.6)
    ax.set_ylim(y0 - 1.0, y1 + 1.6)


def _panel_box(ax):
    """(c) a box's corners, width and length, and its yaw."""
    ax.set_title("(c) box (x, y, yaw, length, width)", fontsize=11, loc="left")
    x, y, yaw, length, width = 0.0, 0.0, np.radians(35.0), 4.0, 2.0
    zero = pv.box_corners([x, y, 0.0, length, width])
    ax.add_patch(Polygon(zero, closed=True, fill=False, ec=GREY, lw=1.0, ls="--"))
    ax.text(
        zero[0, 0] + 0.1,
        zero[0, 1] - 0.05,
        "yaw 0: width along X,\nlength along Y",
        color=GREY,
        fontsize=8.5,
        va="top",
    )
    corners = pv.box_corners([x, y, yaw, length, width])
    ax.add_patch(Polygon(corners, closed=True, fc="#cfe8d4", ec=GREEN, lw=1.6, alpha=0.9))
    ax.plot([x], [y], "k.", ms=6)
    ax.text(x + 0.12, y - 0.1, "[x, y]", fontsize=9, va="top")
    # Heading and yaw arc (counter-clockwise from +Y).
    _arrow(ax, (x, y), (x, y + 3.0), GREY, lw=1.0)
    ax.text(x + 0.05, y + 3.05, "+Y", color=GREY, fontsize=9, va="bottom")
    _arrow(ax, (x, y), (x, y) + 2.9 * _yaw_dir(yaw), GREEN, lw=1.6)
    _yaw_arc(ax, (x, y), 1.2, 0.0, yaw, ORANGE, "yaw", label_r=1.3)
    # Width and length extents along the box's own axes, drawn inside the box.
    u = np.array([np.cos(yaw), np.sin(yaw)])  # R(yaw) [1, 0]: across the box
    v = _yaw_dir(yaw)  # R(yaw) [0, 1]: along the heading
    off = 0.55 * u
    _arrow(ax, off - length / 2 * v, off + length / 2 * v, "k", lw=0.9, style="<|-|>", ms=8)
    ax.text(
        *(off + 0.2 * u - 1.0 * v),
        "length",
        rotation=np.degrees(yaw) - 90,
        fontsize=9,
        ha="center",
        va="center",
    )
    off = -1.45 * v
    _arrow(ax, off - width / 2 * u, off + width / 2 * u, "k", lw=0.9, style="<|-|>", ms=8)
    ax.text(*(off + 0.22 * v), "width", rotation=np.degrees(yaw), fontsize=9, ha="center", va="center")
    names = [
        "0 front-right\n[x, y] + R(yaw)[+w/2, +l/2]",
        "1 front-left\n[x, y] + R(yaw)[−w/2, +l/2]",
        "2 rear-left\n[x, y] + R(yaw)[−w/2, −l/2]",
        "3 rear-right\n[x, y] + R(yaw)[+w/2, −l/2]",
    ]
    offsets = [
        (0.15, 0.1, "left", "bottom"),
        (-0.15, 0.05, "right", "bottom"),
        (0.0, -0.15, "center", "top"),
        (0.15, -0.1, "left", "top"),
    ]
    for k, (name, (dx, dy, ha, va)) in enumerate(zip(names, offsets)):
        ax.plot(*corners[k], "o", color=GREEN, ms=4)
        ax.text(corners[k, 0] + dx, corners[k, 1] + dy, name, fontsize=8.5, ha=ha, va=va)
    ax.text(
        -4.6,
        -3.9,
        "R(yaw) = [[cos, −sin], [sin, cos]];  yaw counter-clockwise from +Y\n"
        "box_corners() returns the corners in this order (counter-clockwise)",
        fontsize=8.5,
        va="bottom",
    )
    ax.set_xlim(-4.7, 4.7)
    ax.set_ylim(-4.0, 3.7)


def _panel_mono(ax):
    """(d) the monocular geometry: image column, viewing ray, local and global yaw."""
    ax.set_title("(d) monocular geometry (plan view)", fontsize=11, loc="left")
    f = 2.2  # image plane distance in figure units
    ray = np.radians(25.0)  # atan2(x, f)
    x_img = f * np.tan(ray)
    depth = 5.0
    X, Y = depth * x_img / f, depth
    # Camera, optical axis, image plane.
    ax.add_patch(
        Polygon(
            [[-0.25, -0.2], [0.25, -0.2], [0.25, 0.12], [-0.25, 0.12]],
            closed=True,
            fc="#dddddd",
            ec="k",
            lw=1,
        )
    )
    ax.plot([0, 0], [0, 6.6], color=GREY, lw=1, ls="--")
    ax.text(-0.08, 4.4, "optical axis\n(plan +Y,\ncamera z)", color=GREY, fontsize=8.5, ha="right", va="top")
    ax.plot([-2.0, 2.2], [f, f], color="k", lw=2)
    ax.text(-2.0, f + 0.08, "image plane", fontsize=8.5, va="bottom")
    ax.plot([0], [f], "k|", ms=8)
    ax.text(0.0, f - 0.1, "cx", ha="center", va="top", fontsize=9)
    ax.plot([x_img], [f], "o", color=BLUE, ms=4)
    ax.text(x_img + 0.05, f - 0.1, "u", ha="left", va="top", fontsize=9, color=BLUE)
    _arrow(ax, (0, f + 0.35), (x_img, f + 0.35), BLUE, lw=1.0, style="<|-|>", ms=7)
    ax.text(x_img / 2, f + 0.42, "x = u − cx", color=BLUE, ha="center", va="bottom", fontsize=9)
    _arrow(ax, (-0.45, 0), (-0.45, f), "k", lw=0.8, style="<|-|>", ms=7)
    ax.text(-0.52, f / 2, "f", ha="right", va="center", fontsize=10)
    # Viewing ray through column u to the object at depth d.
    ax.plot([0, X * 1.2], [0, Y * 1.2], color=BLUE, lw=1.2)
    ax.add_patch(Arc((0, 0), 2.2, 2.2, theta1=90 - np.degrees(ray), theta2=90, color=BLUE, lw=1.2))
    ax.text(0.62, 1.12, "atan2(x, f)", color=BLUE, fontsize=9, ha="left", va="center")
    ax.plot([X, X], [0, Y], color=GREY, lw=0.8, ls=":")
    ax.plot([0, X], [Y, Y], color=GREY, lw=0.8, ls=":")
    ax.text(X, -0.05, "X = d·x / f", ha="center", va="top", fontsize=9)
    ax.text(-0.08, Y, "Y = d", ha="right", va="center", fontsize=9)
    # The object, heading theta (counter-clockwise from +Y); theta_l from the ray.
    theta = np.radians(50.0)
    theta_l = pv.local_yaw(theta, x_img, f)
    corners = pv.box_corners([X, Y, theta, 1.5, 0.75])
    ax.add_patch(Polygon(corners, closed=True, fc="#cfe8d4", ec=GREEN, lw=1.5))
    c = np.array([X, Y])
    _arrow(ax, c, c + 1.5 * _yaw_dir(theta), GREEN, lw=1.6)
    ax.plot([X, X], [Y, Y + 1.6], color=GREY, lw=0.9, ls="--")
    _yaw_arc(ax, c, 0.9, 0.0, theta, ORANGE, "θ", label_r=1.25, fontsize=11)
    _yaw_arc(ax, c, 1.35, -ray, theta, PURPLE, "θ_l", label_r=1.22, fontsize=11)
    ax.text(
        -2.5,
        7.25,
        f"θ = θ_l − atan2(x, f)  (mod 2π)\n"
        f"here θ_l = {np.degrees(theta_l):.0f}°, atan2(x, f) = {np.degrees(ray):.0f}°, "
        f"θ = {np.degrees(theta):.0f}°\n"
        "θ_l: heading relative to the viewing ray\n(KITTI's alpha); θ: relative to +Y (rotation_y)",
        fontsize=9,
        va="top",
        bbox=dict(fc="white", ec="#bbbbbb", boxstyle="round,pad=0.3"),
    )
    ax.set_xlim(-2.6, 4.6)
    ax.set_ylim(-0.7, 7.35)


def _save_small_png(fig, path: Path, dpi: int) -> None:
    """Save fig as a palette PNG (Pillow) or, without Pillow, as matplotlib's RGBA PNG."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, facecolor="white")
    try:
        from PIL import Image
    except ImportError:
        path.write_bytes(buf.getvalue())
        return
    buf.seek(0)
    img = (
        Image.open(buf)
        .convert("RGB")
        .quantize(colors=128, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    )
    img.save(path, optimize=True)


def make_conventions(path: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(12, 11.5))
    for ax in axes.ravel():
        ax.set_aspect("equal")
        ax.axis("off")
    _panel_camera(axes[0, 0])
    _panel_grid(axes[0, 1])
    _panel_box(axes[1, 0])
    _panel_mono(axes[1, 1])
    fig.tight_layout()
    _save_small_png(fig, path, dpi=100)
    plt.close(fig)


def make_demo(path: Path) -> None:
    """Exactly what ``planview demo --out path`` writes."""
    with contextlib.redirect_stdout(io.StringIO()):
        rc = cli.main(["demo", "--out", str(path)])
    if rc != 0:
        raise SystemExit(f"planview demo failed with {rc}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, default=OUT_DIR, help=f"output directory (default {OUT_DIR})")
    args = parser.parse_args()
    args.out_dir.mkdir(parents=True, exist_ok=True)
    for name, make in (("conventions.png", make_conventions), ("demo.png", make_demo)):
        path = args.out_dir / name
        make(path)
        print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KB)")


if __name__ == "__main__":
    main()
