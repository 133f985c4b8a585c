"""The ``planview`` command line: ``planview demo --out plan.png``; ``planview render PATH`` of a KITTI
label_2 file (``--out plan.png``) or directory, an Argoverse 2 scenario (``scenario_<ID>.parquet``) or
sensor log directory (``--out DIR/``, optionally ``--gif``, ``--mp4``) to plan-view PNGs; ``--cmakedir``,
``--includedir``."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core, kitti, pictures
from ._paths import cmake_dir, include_dir
from ._png import write_png

#: The demo's class channels and their colours (the paper's figure style).
DEMO_CLASSES = ("vehicle", "pedestrian", "ego")
DEMO_COLOURS = np.array([[40, 200, 60], [60, 110, 255], [230, 40, 40]], np.uint8)


def demo_scene() -> tuple[np.ndarray, np.ndarray]:
    """A fixed street scene built the paper's way, from monocular detections.

    A 640 px wide camera with a 60 degree field of view sees vehicles and
    pedestrians at given image columns, depths and local yaws; compose_yaw and
    plan_position place them in the plan view. The ego's own box is class 2.
    Returns boxes (N, 5) and classes (N,).
    """
    cam = _core.Camera.from_fov(640, 60.0, height=352)
    rng = np.random.default_rng(7)
    # Two lanes of traffic ahead, one oncoming, parked cars on the right.
    depth = np.array([8.0, 15.0, 24.0, 36.0, 50.0, 12.0, 28.0, 44.0, 10.0, 20.0, 31.0, 58.0])
    lateral = np.array([-1.8, 1.7, -1.9, 1.6, -1.7, -5.3, -5.1, -5.4, 6.5, 6.6, 6.4, 1.8])
    heading = np.array([0.0, 0.05, -0.03, 0.0, 0.02, np.pi, np.pi + 0.04, np.pi, 0.0, 0.0, 0.1, 0.0])
    u = cam.image_column(lateral, depth)
    theta_l = _core.local_yaw(heading, u - cam.cx, cam.f)
    vehicles = _core.boxes_from_detections(cam, u, depth, theta_l, 4.5, 1.9)
    # Pedestrians on both sidewalks and one crossing.
    pd = rng.uniform(6.0, 60.0, 14)
    px = np.where(rng.random(14) < 0.5, -8.5, 9.0) + rng.normal(0.0, 0.4, 14)
    px[0], pd[0] = 0.5, 18.0
    pu = cam.image_column(px, pd)
    pedestrians = _core.boxes_from_detections(cam, pu, pd, rng.uniform(0, 2 * np.pi, 14), 0.6, 0.6)
    ego = np.array([[0.0, 2.25, 0.0, 4.5, 1.9]])
    boxes = np.concatenate([vehicles, pedestrians, ego])
    classes = np.concatenate([np.zeros(len(vehicles)), np.ones(len(pedestrians)), [2]]).astype(np.int32)
    return boxes, classes


def _demo(args: argparse.Namespace) -> int:
    boxes, classes = demo_scene()
    grid = _core.PlanGrid()
    t0 = time.perf_counter()
    img = _core.render(boxes, classes, grid, len(DEMO_CLASSES))
    elapsed = time.perf_counter() - t0
    write_png(args.out, pictures.colorize(img, DEMO_COLOURS))
    counts = {name: int((classes == i).sum()) for i, name in enumerate(DEMO_CLASSES)}
    h, w = grid.size
    print(
        f"planview {_core.__version__}: rendered {len(boxes)} boxes "
        f"({', '.join(f'{n} {k}' for k, n in counts.items())}) into {len(DEMO_CLASSES)} x {h} x {w} "
        f"over X {grid.x_range}, Y {grid.y_range} m in {elapsed * 1e3:.2f} ms"
    )
    for i, name in enumerate(DEMO_CLASSES):
        print(f"  channel {i} {name:<10} {int(img[i].sum()):6d} pixels set")
    print(f"wrote {args.out}")
    return 0


# --- planview render ----------------------------------------------------------------------------

#: The channels of ``planview render`` for KITTI labels: KITTI's classes through
#: kitti.DEFAULT_CLASS_MAP, and the ego.
RENDER_CLASSES = ("vehicle", "pedestrian", "ego")
#: The ego's own box (x, y, yaw, length, width), drawn into the last channel as in the demo.
EGO_BOX = (0.0, 2.25, 0.0, 4.5, 1.9)
#: Suffixes that make an --out a file name; a multi-frame input refuses them rather than create a
#: directory called plan.png.
FILE_SUFFIXES = (".png", ".gif", ".mp4", ".jpg", ".jpeg")
#: Frames per second of --gif and --mp4 by default: the rate of AV2's scenarios and annotations.
DEFAULT_FPS = 10.0


class _UsageError(Exception):
    """A command line that cannot be run as given (exit status 2); the message names the argument."""


class _RenderError(Exception):
    """A problem with one input or output file (exit status 1); the message names it (and the line)."""


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _a(kind: str) -> str:
    """The input kind with its article: "a label directory", "an AV2 scenario"."""
    return f"{'an' if kind[0] in 'AEIOUaeiou' else 'a'} {kind}"


# --- inputs -------------------------------------------------------------------------------------

KITTI_FILE, KITTI_DIR, AV2_SCENARIO, AV2_LOG = (
    "label file",
    "label directory",
    "AV2 scenario",
    "AV2 sensor log",
)


def _input_kind(src: Path) -> str:
    """What PATH is: a directory holding annotations.feather is an AV2 sensor log, any other directory
    a KITTI label directory, a *.parquet file an AV2 scenario, anything else a KITTI label file."""
    if src.is_dir():
        return AV2_LOG if (src / "annotations.feather").is_file() else KITTI_DIR
    return AV2_SCENARIO if src.suffix.lower() == ".parquet" else KITTI_FILE


def _frames_arg(text: str) -> slice:
    """--frames START:STOP[:STEP]: frame numbers >= 0 as in a Python slice, any part may be left out."""
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise argparse.ArgumentTypeError(f"expected START:STOP[:STEP] (e.g. 0:50, 20: or ::5), got {text!r}")
    try:
        start, stop, step = (int(p) if p.strip() else None for p in parts + [""] * (3 - len(parts)))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected integers START:STOP[:STEP], got {text!r}") from None
    if (start is not None and start < 0) or (stop is not None and stop < 0):
        raise argparse.ArgumentTypeError(f"START and STOP are frame numbers >= 0, got {text!r}")
    if step is not None and step < 1:
        raise argparse.ArgumentTypeError(f"STEP must be >= 1, got {text!r}")
    return slice(start, stop, step)


def _jobs_arg(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(
            f"expected a number of threads >= 0 (0: the CPU count), got {text!r}"
        )
    return n


def _fps_arg(text: str) -> float:
    try:
        fps = float(text)
    except ValueError:
        fps = math.nan
    if not (math.isfinite(fps) and fps > 0):
        raise argparse.ArgumentTypeError(f"expected frames per second > 0, got {text!r}")
    return fps


def _select(count: int, frames: slice | None, what: str) -> list[int]:
    """The frame numbers --frames selects of ``count``; a selection of none is a usage error."""
    if frames is None:
        return list(range(count))
    chosen = list(range(count))[frames]
    if not chosen:
        text = ":".join("" if v is None else str(v) for v in (frames.start, frames.stop))
        text += "" if frames.step is None else f":{frames.step}"
        raise _UsageError(
            f"--frames {text} selects no frame: {what} has {_plural(count, 'frame')} (0 to {count - 1})"
        )
    return chosen


# --- outputs ------------------------------------------------------------------------------------


@dataclass
class _Outputs:
    """Where a run writes: PNGs into png_dir (multi-frame inputs, or a directory --out) or to png_file,
    and the animations. Every path is checked before any input is read."""

    png_dir: Path | None = None
    png_file: Path | None = None
    gif: Path | None = None
    mp4: Path | None = None

    def animations(self) -> list[tuple[str, Path]]:
        return [(kind, p) for kind, p in (("gif", self.gif), ("mp4", self.mp4)) if p is not None]


def _names_a_directory(text: str) -> bool:
    return text.endswith(tuple(s for s in (os.sep, os.altsep) if s)) or Path(text).is_dir()


def _file_out(text: str, flag: str, suffix: str | None = None) -> Path:
    """A file path given to ``flag``: its directory must exist (it is not created) and it must not be a
    directory; with ``suffix``, its name must end in it."""
    path = Path(text)
    if text.endswith(tuple(s for s in (os.sep, os.altsep) if s)) or path.is_dir():
        raise _UsageError(f"{flag} {text}: is a directory; {flag} takes a file name")
    if suffix is not None and path.suffix.lower() != suffix:
        raise _UsageError(f"{flag} {text}: expected a file name ending in {suffix}")
    if not path.parent.is_dir():
        hint = "; an --out ending in / names a directory, which is" if flag == "--out" else ""
        raise _UsageError(
            f"{flag} {text}: the directory {path.parent} does not exist (a file's directory is not "
            f"created{hint})"
        )
    return path


def _outputs(args: argparse.Namespace, kind: str) -> _Outputs:
    """The --out, --gif and --mp4 paths of a run (see the --out rules in ``planview render --help``)."""
    outs = _Outputs()
    if args.gif is not None:
        outs.gif = _file_out(args.gif, "--gif", ".gif")
    if args.mp4 is not None:
        outs.mp4 = _file_out(args.mp4, "--mp4", ".mp4")
    text = args.out
    if text == "":
        raise _UsageError("--out: expected a path, got an empty string")
    if kind == KITTI_FILE:
        if text is not None and _names_a_directory(text):
            outs.png_dir = Path(text)
        else:
            outs.png_file = _file_out(text if text is not None else "plan.png", "--out")
    elif text is None:
        if not outs.animations():
            raise _UsageError(
                f"{_a(kind)} renders one PNG per frame: give --out DIR/ (and/or --gif FILE, --mp4 FILE)"
            )
    else:
        path = Path(text)
        if path.suffix.lower() in FILE_SUFFIXES and not _names_a_directory(text):
            hint = (
                " (an animation is --gif FILE or --mp4 FILE)"
                if path.suffix.lower() in (".gif", ".mp4")
                else ""
            )
            raise _UsageError(
                f"--out {text}: {_a(kind)} renders one PNG per frame, so --out names a directory, not a "
                f"{path.suffix} file{hint}; e.g. --out {path.with_suffix('')}{os.sep}"
            )
        if path.exists() and not path.is_dir():
            raise _UsageError(f"--out {text}: is a file; {_a(kind)} needs an output directory")
        outs.png_dir = path
    if outs.png_dir is not None and outs.png_dir.exists() and not outs.png_dir.is_dir():
        raise _UsageError(f"--out {text}: is a file, not a directory")
    files = [p for p in (outs.png_file, outs.gif, outs.mp4) if p is not None]
    if len({p.resolve() for p in files}) < len(files):
        raise _UsageError("--out, --gif and --mp4 name the same file")
    return outs


def _check_animation_writers(outs: _Outputs) -> None:
    """Fails early, before any input is read, when --gif or --mp4 lacks its optional dependency."""
    if outs.gif is not None:
        try:
            import imageio  # noqa: F401
        except ImportError:
            try:
                import PIL  # noqa: F401
            except ImportError:
                raise _RenderError("--gif needs imageio (or Pillow): pip install imageio") from None
    if outs.mp4 is not None:
        try:
            import imageio  # noqa: F401
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise _RenderError(
                "--mp4 needs imageio and imageio-ffmpeg: pip install imageio imageio-ffmpeg"
            ) from None


def _write_animation(kind: str, path: Path, frames: list[np.ndarray], fps: float) -> None:
    """Frames (H, W, 3) uint8 to a GIF (imageio, else Pillow) or an MP4 (imageio with imageio-ffmpeg,
    H.264), written to a temporary name beside ``path`` and renamed, so a failure leaves no partial file."""
    tmp = path.with_name(f"{path.stem}.tmp{path.suffix}")  # the writers pick the format by the suffix
    try:
        if kind == "gif":
            duration_ms = 1000.0 / fps
            try:
                import imageio.v3 as iio
            except ImportError:
                from PIL import Image

                images = [Image.fromarray(f) for f in frames]
                images[0].save(
                    tmp,
                    format="GIF",
                    save_all=True,
                    append_images=images[1:],
                    duration=duration_ms,
                    loop=0,
                )
            else:
                iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=duration_ms, loop=0)
        else:
            import imageio.v2 as iio2

            iio2.mimwrite(tmp, frames, format="FFMPEG", fps=fps, codec="libx264")
        tmp.replace(path)
    except (OSError, RuntimeError, ValueError) as e:
        raise _RenderError(f"{path}: cannot write: {getattr(e, 'strerror', None) or e}") from None
    finally:
        if tmp.exists():
            tmp.unlink()


# --- KITTI --------------------------------------------------------------------------------------


@dataclass
class _Frame:
    label: Path
    name: str
    boxes: np.ndarray | None = None
    classes: np.ndarray | None = None


def _calib_for(label: Path, calib: Path | None) -> Path | None:
    """The calib file of a label file: --calib itself, --calib/<name> for a directory, or KITTI's layout
    (<label>/../../calib/<name>) when that exists."""
    if calib is not None:
        return calib / label.name if calib.is_dir() else calib
    sibling = label.parent.parent / "calib" / label.name
    return sibling if sibling.is_file() else None


def _load(frame: _Frame, calib: Path | None, method: str) -> _Frame:
    """Reads and converts one frame; _RenderError names the file (and line) of any problem."""
    calib_path = _calib_for(frame.label, calib)
    try:
        labels = kitti.read_labels(frame.label)
        camera = None
        if method == "monocular":
            if calib_path is None:
                raise _RenderError(f"{frame.label}: the monocular method needs a calib file (--calib)")
            camera = kitti.read_calib(calib_path).camera
        boxes, classes, _ = kitti.to_boxes(labels, camera, method)
    except OSError as e:
        raise _RenderError(f"{e.filename or frame.label}: cannot read: {e.strerror or e}") from None
    except ValueError as e:
        msg = str(e)  # read_labels and read_calib start with "<file>:<line>: "; to_boxes names the line
        if not msg.startswith((str(frame.label), str(calib_path))):
            msg = f"{frame.label}: {msg}"
        raise _RenderError(msg) from None
    ego = len(RENDER_CLASSES) - 1
    frame.boxes = np.concatenate([boxes, [EGO_BOX]])
    frame.classes = np.concatenate([classes, [ego]]).astype(np.int32)
    return frame


def _kitti_grid(args: argparse.Namespace) -> _core.PlanGrid:
    """The grid of --view: the paper's for travel; for north the same size centred on the ego and
    turned by --heading (degrees counter-clockwise from north)."""
    if args.view == "travel":
        if args.heading is not None:
            raise _UsageError("--heading is only used with --view north")
        return _core.PlanGrid()
    if args.heading is None:
        raise _UsageError(
            "--view north needs --heading DEG (the ego's heading, degrees counter-clockwise from "
            "north; a compass bearing b is --heading -b)"
        )
    if not math.isfinite(args.heading):
        raise _UsageError(f"--heading must be a finite number of degrees, got {args.heading}")
    return _core.PlanGrid(
        x_range=(-32.0, 32.0), y_range=(-32.0, 32.0), ego_heading=math.radians(args.heading)
    )


@dataclass
class _Job:
    """Everything read and checked before anything is written: a PNG name per frame, a function
    drawing frame k as an (H, W, 3) uint8 picture, and the summary (without the time)."""

    names: list[str]
    draw: Callable[[int], np.ndarray]
    summary: str


def _kitti_job(args: argparse.Namespace, src: Path, kind: str, jobs: int) -> _Job:
    grid = _kitti_grid(args)
    method = args.method or "3d"
    calib = Path(args.calib) if args.calib else None
    if calib is not None and not calib.exists():
        raise _RenderError(f"{calib}: no such calib file or directory")
    if kind == KITTI_DIR:
        labels = sorted(p for p in src.glob("*.txt") if p.is_file())
        if not labels:
            raise _RenderError(f"{src}: no *.txt label files")
        labels = [labels[k] for k in _select(len(labels), args.frames, f"{src}")]
    else:
        if args.frames is not None:
            raise _UsageError("--frames selects frames of a label directory, an AV2 scenario or a sensor log")
        labels = [src]
    frames = [_Frame(p, p.stem + ".png") for p in labels]
    # Read every frame first: a malformed file stops the run before any PNG is written.
    loaded, errors = _run_parallel(lambda f: _load(f, calib, method), frames, jobs, None)
    if errors:
        for msg in errors:
            print(f"planview render: {msg}", file=sys.stderr)
        noun = "file" if len(frames) == 1 else "files"
        raise _RenderError(f"{len(errors)} of {len(frames)} {noun} failed; nothing written")
    counts = {name: 0 for name in RENDER_CLASSES[:-1]}
    for f in loaded:
        for i, name in enumerate(RENDER_CLASSES[:-1]):
            counts[name] += int((f.classes == i).sum())
    per_class = ", ".join(f"{n} {k}" for k, n in counts.items())
    summary = (
        f"{_plural(len(frames), 'frame')}, {_plural(sum(counts.values()), 'object')} ({per_class}) "
        f"by the {method} method"
        + (f", north up (heading {args.heading:g} deg)" if args.view == "north" else "")
        + (", coverage mode" if args.mode == "coverage" else "")
    )

    def draw(k: int) -> np.ndarray:
        f = loaded[k]
        return pictures.colorize(_core.render(f.boxes, f.classes, grid, len(RENDER_CLASSES), mode=args.mode))

    return _Job([f.name for f in frames], draw, summary)


# --- Argoverse 2 --------------------------------------------------------------------------------


def _default_map(scenario: Path) -> Path | None:
    """The log_map_archive_*.json beside a scenario file (AV2's layout): the one named after the
    scenario's id, else the only one; None when there is none."""
    found = sorted(scenario.parent.glob("log_map_archive_*.json"))
    scenario_id = scenario.stem.removeprefix("scenario_")
    named = scenario.parent / f"log_map_archive_{scenario_id}.json"
    if named in found or len(found) == 1:
        return named if named in found else found[0]
    if found:
        raise _UsageError(
            f"{scenario}: {len(found)} log_map_archive_*.json files beside it and none named after the "
            "scenario; choose one with --map"
        )
    return None


def _av2_job(args: argparse.Namespace, src: Path, kind: str) -> _Job:
    for flag, value in (("--calib", args.calib), ("--method", args.method)):
        if value is not None:
            raise _UsageError(f"{flag} is for KITTI labels, not {_a(kind)}")
    if args.heading is not None:
        raise _UsageError(
            f"--heading is for KITTI labels: {_a(kind)} carries the ego's pose (--view north uses it)"
        )
    if kind == AV2_LOG and args.map is not None:
        raise _UsageError("--map is for AV2 scenario files; a sensor log reads the map in its map/ directory")
    try:
        from . import av2
    except ImportError as e:
        raise _RenderError(
            f"reading Argoverse 2 files needs planview.av2 and its dependencies: {e}"
        ) from None
    try:
        if kind == AV2_SCENARIO:
            if not src.is_file():
                raise _RenderError(f"{src}: no such file")
            map_json = Path(args.map) if args.map is not None else _default_map(src)
            if args.map is not None and not map_json.is_file():
                raise _RenderError(f"--map {args.map}: no such file")
            log = av2.read_scenario(src, map_json=map_json)
            if map_json is None:
                print(
                    f"planview render: no log_map_archive_*.json beside {src}; drawing the objects "
                    "without a map (give --map JSON)",
                    file=sys.stderr,
                )
            count, name = log.num_steps, src.stem.removeprefix("scenario_")
            what = f"scenario {name}"
        else:
            log = av2.read_sensor_log(src)
            count, name = len(log), src.name
            what = f"sensor log {name}"
        chosen = _select(count, args.frames, f"{kind} {src}")
        samples = [log.sample(t) for t in chosen]
    except ImportError as e:  # pyarrow, an optional dependency; the message says how to install it
        raise _RenderError(str(e)) from None
    except (OSError, ValueError, KeyError) as e:
        raise _RenderError(f"{src}: cannot read {_a(kind)}: {e}") from None
    dtype = np.uint8 if args.mode == "binary" else np.float32  # colorize reads coverages in [0, 1]
    spec = av2.spec(mode=args.mode, dtype=dtype, view=args.view)
    # prepare checks each sample's boxes, classes and pose before anything is drawn.
    try:
        for t, sample in zip(chosen, samples):
            spec.prepare(sample, name=f"frame {t}")
    except (TypeError, ValueError) as e:
        raise _RenderError(f"{src}: {e}") from None
    # Objects by class name (several classes may share a channel), in the spec's order.
    channel_names = spec.channel_names
    counts = dict.fromkeys(spec.classes, 0)
    for sample in samples:
        for c in sample["classes"]:
            cls = c if isinstance(c, str) else channel_names[int(c)]
            counts[cls] = counts.get(cls, 0) + 1
    per_class = ", ".join(f"{n} {k}" for k, n in counts.items())
    summary = (
        f"{_plural(len(chosen), 'frame')} of {what}, "
        f"{_plural(sum(counts.values()), 'object')} ({per_class}), {args.view} view, {args.mode} mode"
    )
    return _Job([f"{name}_{t:04d}.png" for t in chosen], lambda k: spec.colorize(spec(samples[k])), summary)


# --- running ------------------------------------------------------------------------------------


class _Progress:
    """tqdm when it is installed, else a plain "k/n" line on stderr about every 5 %."""

    def __init__(self, total: int, desc: str):
        self.total, self.done, self.desc = total, 0, desc
        try:
            from tqdm import tqdm
        except ImportError:
            self.bar = None
        else:
            self.bar = tqdm(total=total, desc=desc, unit="frame", file=sys.stderr)

    def update(self) -> None:
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
        elif self.done == self.total or self.done % max(1, self.total // 20) == 0:
            print(f"{self.desc}: {self.done}/{self.total} frames", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _run_parallel(fn, items, jobs: int, progress: _Progress | None):
    """fn over items on a thread pool (the renderer releases the GIL); returns (results, error messages),
    results in input order with None where fn failed."""
    results, errors = [None] * len(items), []
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(fn, it) for it in items]
        for k, fut in enumerate(futures):
            try:
                results[k] = fut.result()
            except _RenderError as e:
                errors.append(str(e))
            if progress is not None:
                progress.update()
    return results, errors


def _write(job: _Job, outs: _Outputs, jobs: int, fps: float) -> None:
    """Draws every frame on the thread pool, writes its PNG and then the animations."""
    if outs.png_dir is not None:
        try:
            outs.png_dir.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise _RenderError(f"{outs.png_dir}: cannot create: {e.strerror or e}") from None
    keep = bool(outs.animations())  # the animations need every frame, in order

    def frame(k: int) -> np.ndarray | None:
        rgb = job.draw(k)
        path = outs.png_file if outs.png_file is not None else None
        if outs.png_dir is not None:
            path = outs.png_dir / job.names[k]
        if path is not None:
            try:
                pictures.save_png(path, rgb)
            except OSError as e:
                raise _RenderError(f"{path}: cannot write: {e.strerror or e}") from None
        return rgb if keep else None

    n = len(job.names)
    progress = _Progress(n, "planview render") if n > 1 else None
    try:
        rgbs, errors = _run_parallel(frame, list(range(n)), jobs, progress)
    finally:
        if progress is not None:
            progress.close()
    if errors:
        for msg in errors:
            print(f"planview render: {msg}", file=sys.stderr)
        raise _RenderError(f"{len(errors)} of {_plural(n, 'frame')} could not be written")
    for kind, path in outs.animations():
        _write_animation(kind, path, rgbs, fps)


def _render(args: argparse.Namespace) -> int:
    try:
        src = Path(args.path)
        kind = _input_kind(src)
        if args.map is not None and kind in (KITTI_FILE, KITTI_DIR):
            raise _UsageError("--map is for AV2 scenario files")
        if args.fps is not None and args.gif is None and args.mp4 is None:
            raise _UsageError("--fps is the frame rate of --gif and --mp4; give one of them")
        outs = _outputs(args, kind)
        _check_animation_writers(outs)
        jobs = args.jobs or min(32, os.cpu_count() or 1)
        t0 = time.perf_counter()
        if kind in (KITTI_FILE, KITTI_DIR):
            job = _kitti_job(args, src, kind, jobs)
        else:
            job = _av2_job(args, src, kind)
        _write(job, outs, jobs, args.fps or DEFAULT_FPS)
        elapsed = time.perf_counter() - t0
    except _UsageError as e:
        print(f"planview render: {e}", file=sys.stderr)
        return 2
    except _RenderError as e:
        print(f"planview render: {e}", file=sys.stderr)
        return 1
    print(f"planview {_core.__version__}: {job.summary} in {elapsed:.2f} s")
    if outs.png_dir is not None or outs.png_file is not None:
        print(f"wrote {outs.png_dir if outs.png_dir is not None else outs.png_file}")
    for _, path in outs.animations():
        print(f"wrote {path}")
    return 0


_RENDER_DESCRIPTION = """\
Render plan views to PNGs, one per frame, on a thread pool. PATH is one of:

  a KITTI label_2 file         one PNG (default plan.png): vehicles green, pedestrians blue, the ego
                               red, on the paper's 512 x 512 grid over 64 m x 64 m;
  a directory of label files   one PNG per *.txt, named after it (NAME.txt -> OUT/NAME.png);
  an AV2 scenario              a motion-forecasting scenario_<ID>.parquet, with the map of --map or
                               else of the log_map_archive_*.json beside it: one PNG per step,
                               OUT/<ID>_<step:04d>.png;
  an AV2 sensor log            a directory holding annotations.feather (its map from map/): one PNG
                               per annotated timestamp, OUT/<LOG>_<index:04d>.png, the index in the
                               log's sorted timestamps.

AV2 frames are drawn by planview.av2.spec (--view, --mode) and painted by its colorize, the map
layers under the objects; a frame's number in its name is its place in the whole log, whatever
--frames selects."""

_RENDER_EPILOG = """\
--out rules:
  * an --out ending in / or naming an existing directory is a directory: the PNGs go into it, and it
    is created, with its parents, when missing;
  * any other --out is a file, for a single label file only; its directory must exist (it is not
    created: a typo makes an error, not a new directory);
  * a multi-frame input (a label directory, a scenario, a sensor log) always writes into a
    directory: a bare name (--out plans) is one, an --out ending in .png, .gif, .mp4 or .jpg is
    refused; with --gif or --mp4 it may be left out, to write only the animation;
  * --gif and --mp4 are files, their directory must exist.
Every input is read and checked before anything is written, and PNGs are written to a temporary
name and renamed. Exit status: 0 done; 1 an input could not be read, an output could not be
written or an optional dependency is missing; 2 a command line that cannot be run as given (nothing
written)."""


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``planview`` and ``python -m planview``."""
    parser = argparse.ArgumentParser(prog="planview", description="Monocular plan views.")
    parser.add_argument("--version", action="version", version=f"planview {_core.__version__}")
    parser.add_argument("--cmakedir", action="store_true", help="print the CMake package directory and exit")
    parser.add_argument("--includedir", action="store_true", help="print the C++ include directory and exit")
    sub = parser.add_subparsers(dest="command")
    demo = sub.add_parser("demo", help="render a built-in street scene to a PNG")
    demo.add_argument("--out", default="plan.png", help="output PNG path (default plan.png)")
    render = sub.add_parser(
        "render",
        help="render KITTI labels or Argoverse 2 scenarios and sensor logs to plan-view PNGs",
        description=_RENDER_DESCRIPTION,
        epilog=_RENDER_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    render.add_argument(
        "path", metavar="PATH", help="a KITTI label file or directory, an AV2 scenario .parquet or sensor log"
    )
    render.add_argument(
        "--out",
        metavar="OUT",
        help="a directory (ending in /, or existing; created when missing) or, for a single label file, a "
        "PNG file (default plan.png) in an existing directory; see the rules below",
    )
    render.add_argument(
        "--frames",
        type=_frames_arg,
        metavar="START:STOP[:STEP]",
        help="render only these frames of a multi-frame input, as a Python slice of the frame numbers "
        "(0-based; e.g. 0:50, 20:, ::10)",
    )
    render.add_argument(
        "--view",
        choices=("travel", "north"),
        default="travel",
        help="travel: the direction of travel up, the ego at the bottom centre (default); north: north "
        "up, the ego at the centre (KITTI labels: of a 64 m x 64 m grid, turned by --heading; AV2: turned "
        "by each frame's ego pose)",
    )
    render.add_argument(
        "--mode",
        choices=("binary", "coverage"),
        default="binary",
        help="binary: a pixel is painted when its centre is inside (default); coverage: blended by the "
        "exact fraction of its area covered (anti-aliased, float32)",
    )
    render.add_argument(
        "--jobs", type=_jobs_arg, default=0, help="worker threads (default 0: the CPU count, at most 32)"
    )
    av2_args = render.add_argument_group("Argoverse 2")
    av2_args.add_argument(
        "--map",
        metavar="JSON",
        help="the scenario's log_map_archive_*.json (default: the one beside the .parquet; without one "
        "the objects are drawn alone)",
    )
    anim = render.add_argument_group(
        "animations (need imageio: pip install imageio; for MP4 also imageio-ffmpeg)"
    )
    anim.add_argument("--gif", metavar="FILE", help="also write the frames as an animated GIF (looping)")
    anim.add_argument("--mp4", metavar="FILE", help="also write the frames as an H.264 MP4 video")
    anim.add_argument(
        "--fps",
        type=_fps_arg,
        help=f"frames per second of --gif and --mp4 (default {DEFAULT_FPS:g}, AV2's rate)",
    )
    kitti_args = render.add_argument_group("KITTI labels")
    kitti_args.add_argument(
        "--calib",
        help="calib file, or a directory of calib files named like the labels (default: KITTI's layout, "
        "LABEL/../../calib/NAME, when it exists); needed by --method monocular",
    )
    kitti_args.add_argument(
        "--method",
        choices=("3d", "monocular"),
        help="3d: from the 3D labels (default); monocular: the paper's path from the 2D box, depth and alpha",
    )
    kitti_args.add_argument(
        "--heading",
        type=float,
        metavar="DEG",
        help="the ego's heading for --view north (required there): degrees counter-clockwise from "
        "north, like a box yaw (a compass bearing b, clockwise, is --heading -b); the same for every frame",
    )
    args = parser.parse_args(argv)
    if args.cmakedir:
        print(cmake_dir())
        return 0
    if args.includedir:
        print(include_dir())
        return 0
    if args.command == "demo":
        try:
            return _demo(args)
        except OSError as e:
            print(f"planview demo: cannot write {args.out}: {e}", file=sys.stderr)
            return 1
    if args.command == "render":
        return _render(args)
    parser.print_help()
    return 2
