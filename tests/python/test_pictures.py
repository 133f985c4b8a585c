"""pv.colorize, pv.save_png and pv.side_by_side against hand-computed pixel values."""

from __future__ import annotations

import sys

import numpy as np
import planview as pv
import pytest

GREEN, BLUE, RED, GREY, BG = (40, 200, 60), (60, 110, 255), (230, 40, 40), (150, 150, 150), (24, 24, 24)


def test_colorize_binary_default_palette_later_channels_on_top():
    img = np.zeros((3, 2, 3), np.uint8)
    img[0, 0, 0] = 1  # vehicle only
    img[1, 0, 1] = 1  # pedestrian only
    img[2, 1, 0] = 1  # ego only
    img[0, 1, 1] = img[2, 1, 1] = 1  # vehicle under the ego: red on top
    img[0, 0, 2] = img[1, 0, 2] = 1  # vehicle under a pedestrian: blue on top
    rgb = pv.colorize(img)
    assert rgb.dtype == np.uint8 and rgb.shape == (2, 3, 3)
    assert rgb.tolist() == [[list(GREEN), list(BLUE), list(BLUE)], [list(RED), list(RED), list(BG)]]


def test_colorize_map_channels_are_grey():
    img = np.zeros((5, 1, 3), bool)
    img[3, 0, 0] = img[4, 0, 1] = True
    img[0, 0, 2] = img[4, 0, 2] = True  # the map channel 4 lies on top of channel 0
    assert pv.colorize(img).tolist() == [[list(GREY), list(GREY), list(GREY)]]


def test_colorize_coverage_blends_in_order():
    img = np.zeros((2, 1, 2), np.float32)
    img[0, 0, 0] = 0.5  # (24 + 40) / 2, (24 + 200) / 2, (24 + 60) / 2
    img[0, 0, 1] = 0.5
    img[1, 0, 1] = 0.25  # then 0.75 (32, 112, 42) + 0.25 (60, 110, 255) = (39, 111.5, 95.25)
    rgb = pv.colorize(img)
    assert rgb[0, 0].tolist() == [32, 112, 42]
    assert rgb[0, 1].tolist() == [39, 112, 95]  # 111.5 rounds to even


def test_colorize_clips_values_and_nan():
    img = np.array([[[2.0, -1.0, np.nan, 1.0]]])
    assert pv.colorize(img).tolist() == [[list(GREEN), list(BG), list(BG), list(GREEN)]]


def test_colorize_custom_palette_and_background():
    img = np.array([[[1, 0]], [[1, 1]]], np.uint8)
    rgb = pv.colorize(img, palette=[[255, 0, 0], [0, 0, 255], [9, 9, 9]], background=(0, 0, 0))
    assert rgb.tolist() == [[[0, 0, 255], [0, 0, 255]]]
    img = np.array([[[0.2]]])  # 0.8 * 100 + 0.2 * 200 = 120
    assert pv.colorize(img, palette=[[200, 200, 200]], background=(100, 100, 100)).tolist() == [[[120] * 3]]


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"img": np.zeros((2, 2))}, "img: expected shape (C, H, W)"),
        ({"img": np.array([[["a"]]])}, "img: expected a numeric"),
        ({"palette": [[1, 2, 3]]}, "palette: expected shape (K, 3) with K >= 2"),
        ({"palette": [[1, 2], [3, 4]]}, "palette"),
        ({"palette": [[0, 0, 300], [0, 0, 0]]}, "palette: colours must be numbers in [0, 255]"),
        ({"background": (1, 2)}, "background"),
    ],
)
def test_colorize_bad_inputs(kwargs, words):
    args = {"img": np.zeros((2, 3, 3))}
    args.update(kwargs)
    with pytest.raises(ValueError) as e:
        pv.colorize(**args)
    assert words in str(e.value)


# --- save_png -------------------------------------------------------------------------------------


def _image():
    rgb = np.zeros((3, 4, 3), np.uint8)
    rgb[0, 0] = (255, 0, 0)
    rgb[2, 3] = (1, 2, 3)
    rgb[1, :, 1] = np.arange(4) * 60
    return rgb


def test_save_png_with_pillow_round_trips(tmp_path):
    Image = pytest.importorskip("PIL.Image")
    p = tmp_path / "a.png"
    pv.save_png(p, _image())
    assert sorted(x.name for x in tmp_path.iterdir()) == ["a.png"]  # no temporary left
    with Image.open(p) as im:
        assert im.mode == "RGB" and im.size == (4, 3)
        np.testing.assert_array_equal(np.asarray(im), _image())


def test_save_png_without_pillow_uses_builtin_writer(tmp_path, monkeypatch):
    import planview.pictures

    calls = []
    builtin = planview.pictures.write_png
    p = tmp_path / "b.png"
    with monkeypatch.context() as m:
        m.setitem(sys.modules, "PIL", None)  # import PIL now raises ImportError
        m.setattr(planview.pictures, "write_png", lambda path, rgb: (calls.append(path), builtin(path, rgb)))
        pv.save_png(str(p), _image())
    assert [str(c) for c in calls] == [str(p)]
    data = p.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    Image = pytest.importorskip("PIL.Image")  # an independent decoder
    with Image.open(p) as im:
        np.testing.assert_array_equal(np.asarray(im.convert("RGB")), _image())


def test_save_png_failing_write_leaves_nothing(tmp_path, monkeypatch):
    import planview.pictures

    def failing(path, rgb):  # the built-in writer dying after its temporary file was begun
        (tmp_path / "e.png.tmp").write_bytes(b"\x89PNG partial")
        raise OSError(28, "No space left on device")

    with monkeypatch.context() as m:
        m.setitem(sys.modules, "PIL", None)
        m.setattr(planview.pictures, "write_png", failing)
        with pytest.raises(OSError):
            pv.save_png(tmp_path / "e.png", _image())
    assert list(tmp_path.iterdir()) == []


def test_save_png_bad_input_writes_nothing(tmp_path):
    for bad in (np.zeros((3, 4), np.uint8), np.zeros((3, 4, 3), np.float32), np.zeros((3, 4, 4), np.uint8)):
        with pytest.raises(ValueError, match="rgb"):
            pv.save_png(tmp_path / "c.png", bad)
    with pytest.raises(OSError):
        pv.save_png(tmp_path / "missing_dir" / "d.png", _image())
    assert list(tmp_path.iterdir()) == []


# --- side_by_side ---------------------------------------------------------------------------------


def _numbered(h, w, offset=0):
    """An (h, w, 3) image whose pixel (r, c) is (offset + r, c, 7)."""
    rgb = np.zeros((h, w, 3), np.uint8)
    rgb[..., 0] = offset + np.arange(h)[:, None]
    rgb[..., 1] = np.arange(w)[None, :]
    rgb[..., 2] = 7
    return rgb


def test_side_by_side_same_height_concatenates():
    front, plan = _numbered(2, 3), _numbered(2, 2, 100)
    out = pv.side_by_side(front, plan)
    assert out.shape == (2, 5, 3)
    np.testing.assert_array_equal(out[:, :3], front)
    np.testing.assert_array_equal(out[:, 3:], plan)


def test_side_by_side_downsizes_plan_by_nearest_neighbour():
    # plan 4 x 4 to height 2: width 4 * 2 / 4 = 2; rows floor((r + .5) * 4 / 2) = 1, 3; columns 1, 3
    out = pv.side_by_side(_numbered(2, 3), _numbered(4, 4, 100))
    assert out.shape == (2, 5, 3)
    assert out[:, 3:, 0].tolist() == [[101, 101], [103, 103]]
    assert out[:, 3:, 1].tolist() == [[1, 3], [1, 3]]


def test_side_by_side_upsizes_plan_by_nearest_neighbour():
    # plan 3 x 2 to height 5: width round(2 * 5 / 3) = 3; rows floor((r + .5) 3 / 5) = 0, 0, 1, 2, 2;
    # columns floor((c + .5) 2 / 3) = 0, 1, 1
    out = pv.side_by_side(_numbered(5, 1), _numbered(3, 2, 50))
    assert out.shape == (5, 4, 3)
    assert out[:, 1:, 0].tolist() == [[50] * 3, [50] * 3, [51] * 3, [52] * 3, [52] * 3]
    assert out[:, 1:, 1].tolist() == [[0, 1, 1]] * 5
    assert (out[:, 0, 0] == np.arange(5)).all()


def test_side_by_side_bad_inputs():
    with pytest.raises(ValueError, match="front_rgb"):
        pv.side_by_side(np.zeros((2, 2)), _numbered(2, 2))
    with pytest.raises(ValueError, match="plan_rgb"):
        pv.side_by_side(_numbered(2, 2), np.zeros((2, 2, 3), np.float64))
