// Bindings of raster/polygon.hpp and raster/polyline.hpp: pv.render_polygons,
// pv.render_polylines and pv.render_history (map layers and the ego history).
//
// These draw into `out` without zeroing it (max compositing), so layers compose
// with pv.render's output; without `out` a zeroed array is created. Every argument
// is converted and checked, C++ preconditions included, before the GIL is released
// and anything is written.

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "arguments.hpp"
#include "common.hpp"
#include "planview/grid.hpp"
#include "planview/raster/polygon.hpp"
#include "planview/raster/polyline.hpp"

namespace planview::bindings {

namespace {

using GridD = PlanGrid<double>;
using ArrayD = py::array_t<double, py::array::c_style>;

/// A real number (Python or numpy scalar, 0-d array), not None, bool or str.
double real_arg(const py::object& obj, const char* name) {
  if (obj.is_none() || PyBool_Check(obj.ptr()) || PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr()))
    throw py::type_error(std::string(name) + ": expected a number");
  PyObject* f = PyNumber_Float(obj.ptr());
  if (!f) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + ": expected a number");
  }
  const double v = PyFloat_AsDouble(f);
  Py_DECREF(f);
  return v;
}

int num_classes_arg(const py::object& obj) { return checked_num_classes(int_arg(obj, "num_classes")); }

/// The i-th element of a sequence argument (a list, tuple or the first axis of an array).
std::vector<py::object> sequence_arg(const py::object& obj, const char* name, const char* what) {
  if (obj.is_none() || PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr()) || !PySequence_Check(obj.ptr()))
    throw py::type_error(std::string(name) + ": expected a list of " + what);
  py::sequence s = py::reinterpret_borrow<py::sequence>(obj);
  std::vector<py::object> items;
  items.reserve(py::len(s));
  for (std::size_t i = 0; i < py::len(s); ++i) items.push_back(s[i]);
  return items;
}

/// An (M, 2) float64 array of plan points; an empty sequence is zero vertices.
ArrayD points_arg(const py::object& obj, const std::string& name, bool allow_yaw = false) {
  if (obj.is_none()) throw py::type_error(name + ": expected an (M, 2) array, got None");
  ArrayD arr = as_float64(obj, name.c_str());
  if (arr.ndim() == 1 && arr.size() == 0) return ArrayD(std::vector<py::ssize_t>{0, 2});
  if (allow_yaw && arr.ndim() == 2 && arr.shape(1) == 3) {
    // (x, y, yaw): keep (x, y), C-contiguous.
    ArrayD xy(std::vector<py::ssize_t>{arr.shape(0), 2});
    for (py::ssize_t i = 0; i < arr.shape(0); ++i) {
      xy.mutable_data()[2 * i] = arr.data()[3 * i];
      xy.mutable_data()[2 * i + 1] = arr.data()[3 * i + 1];
    }
    return xy;
  }
  if (arr.ndim() != 2 || arr.shape(1) != 2)
    throw py::value_error(name +
                          (allow_yaw ? ": expected shape (T, 2) or (T, 3)" : ": expected shape (M, 2) of (X, Y)"));
  return arr;
}

/// k channel ids in [0, num_classes) from an integer sequence or array.
std::vector<int> channels_arg(const py::object& obj, std::size_t k, int num_classes) {
  py::array arr = py::array::ensure(obj);
  if (obj.is_none() || !arr) {
    PyErr_Clear();
    throw py::type_error("channels: expected an integer array");
  }
  const char kind = arr.dtype().kind();
  const bool empty_list = arr.size() == 0 && kind == 'f';
  if (kind != 'i' && kind != 'u' && !empty_list)
    throw py::type_error("channels: expected integers, got dtype " + std::string(py::str(arr.dtype())));
  if (arr.ndim() != 1 || static_cast<std::size_t>(arr.size()) != k)
    throw py::value_error("channels: expected shape (" + std::to_string(k) + ",), one per shape");
  std::vector<int> ids(k);
  if (k == 0) return ids;
  if (kind == 'u') {
    auto u = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
    for (std::size_t i = 0; i < k; ++i) {
      if (u.data()[i] >= static_cast<std::uint64_t>(num_classes))
        throw py::value_error("channels: id " + std::to_string(u.data()[i]) + " at " + std::to_string(i) +
                              " is outside [0, num_classes)");
      ids[i] = static_cast<int>(u.data()[i]);
    }
    return ids;
  }
  auto s = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
  for (std::size_t i = 0; i < k; ++i) {
    const std::int64_t c = s.data()[i];
    if (c < 0 || c >= num_classes)
      throw py::value_error("channels: id " + std::to_string(c) + " at " + std::to_string(i) +
                            " is outside [0, num_classes)");
    ids[i] = static_cast<int>(c);
  }
  return ids;
}

/// Raises ValueError naming `name` unless v can be drawn into `kind`: finite; within
/// float32 range for float32; for uint8 within [0, 255] (stored rounded), or [0, 1] in
/// coverage mode (stored as round(255 * v * coverage)).
void check_value(double v, OutType kind, const std::string& name, bool coverage) {
  if (!std::isfinite(v)) throw py::value_error(name + ": is not finite");
  if (kind == OutType::f32 && std::fabs(v) > double(FLT_MAX)) throw py::value_error(name + ": overflows float32");
  if (kind == OutType::u8 && !coverage && !(v >= 0.0 && v <= 255.0))
    throw py::value_error(name + ": is outside [0, 255] (the range of a uint8 output)");
  if (kind == OutType::u8 && coverage && !(v >= 0.0 && v <= 1.0))
    throw py::value_error(name + ": is outside [0, 1] (uint8 in coverage mode stores round(255 * value * coverage))");
}

/// mode='binary' (false) or 'coverage' (true).
bool coverage_arg(const py::object& mode) {
  if (!PyUnicode_Check(mode.ptr())) throw py::type_error("mode: expected 'binary' or 'coverage'");
  const std::string s = mode.cast<std::string>();
  if (s == "binary") return false;
  if (s == "coverage") return true;
  throw py::value_error("mode: expected 'binary' or 'coverage', got " + std::string(py::repr(mode)));
}

/// Coverage mode has no bool output: TypeError naming out or dtype.
void check_coverage_kind(bool coverage, OutType kind, const py::object& out) {
  if (coverage && kind == OutType::boolean)
    throw py::type_error(std::string(out.is_none() ? "dtype" : "out") +
                         ": bool is not supported by mode='coverage' (use float32, float64 or uint8)");
}

template <typename Out>
Out to_out(double v) {
  if constexpr (std::is_same<Out, bool>::value) {
    return v != 0.0;
  } else if constexpr (std::is_same<Out, std::uint8_t>::value) {
    return static_cast<std::uint8_t>(std::lround(v));
  } else {
    return static_cast<Out>(v);
  }
}

/// The output: the caller's `out` after checks (drawn into, not zeroed), or a new
/// zeroed array of `dtype` (or `fallback`).
py::array out_arg(const py::object& out, const py::object& dtype, const GridD& grid, int num_classes, OutType fallback,
                  OutType& kind) {
  if (out.is_none()) check_output_size(1, num_classes, grid, dtype.is_none() ? fallback : dtype_arg(dtype));
  py::array arr = prepare_out(out, dtype, {num_classes, grid.height, grid.width}, kind, fallback);
  if (out.is_none()) std::memset(arr.mutable_data(), 0, static_cast<std::size_t>(arr.nbytes()));
  return arr;
}

/// Calls f with the typed output pointer.
template <typename F>
void with_out(OutType kind, void* data, F&& f) {
  switch (kind) {
    case OutType::u8:
      return f(static_cast<std::uint8_t*>(data));
    case OutType::boolean:
      return f(static_cast<bool*>(data));
    case OutType::f32:
      return f(static_cast<float*>(data));
    case OutType::f64:
      return f(static_cast<double*>(data));
  }
}

py::object render_polygons_py(const py::object& polygons, const py::object& channels, const py::object& grid_,
                              const py::object& num_classes_, const py::object& value_, const py::object& out,
                              const py::object& dtype, const py::object& mode) {
  const std::vector<py::object> items = sequence_arg(polygons, "polygons", "(M, 2) arrays");
  std::vector<ArrayD> polys;
  polys.reserve(items.size());
  for (std::size_t i = 0; i < items.size(); ++i)
    polys.push_back(points_arg(items[i], "polygons[" + std::to_string(i) + "]"));
  const GridD& grid = grid_arg(grid_);
  const int num_classes = num_classes_arg(num_classes_);
  const std::vector<int> ch = channels_arg(channels, polys.size(), num_classes);
  const double value = real_arg(value_, "value");
  const bool coverage = coverage_arg(mode);
  OutType kind;
  py::array result = out_arg(out, dtype, grid, num_classes, coverage ? OutType::f32 : OutType::u8, kind);
  check_coverage_kind(coverage, kind, out);
  check_value(value, kind, "value", coverage);
  for (std::size_t i = 0; i < polys.size(); ++i)  // std::invalid_argument becomes ValueError
    check_polygon_args(polys[i].data(), static_cast<std::size_t>(polys[i].shape(0)), grid,
                       "polygons[" + std::to_string(i) + "]");
  with_out(kind, result.mutable_data(), [&](auto* dst) {
    using Out = std::remove_pointer_t<decltype(dst)>;
    const Out v = to_out<Out>(value);
    py::gil_scoped_release release;
    PolygonScratch scratch;
    for (std::size_t i = 0; i < polys.size(); ++i) {
      const std::size_t m = static_cast<std::size_t>(polys[i].shape(0));
      Out* channel = dst + grid.num_pixels() * ch[i];
      if constexpr (!std::is_same<Out, bool>::value) {
        if (coverage) {
          fill_polygon_coverage(polys[i].data(), m, grid, value, channel, scratch);
          continue;
        }
      }
      fill_polygon(polys[i].data(), m, grid, v, channel, scratch);
    }
  });
  return std::move(result);
}

/// thickness: one number for all k polylines, or (k,) of them; each finite and > 0.
std::vector<double> thickness_arg(const py::object& obj, std::size_t k) {
  if (obj.is_none() || PyBool_Check(obj.ptr())) throw py::type_error("thickness: expected a number or an array");
  ArrayD arr = as_float64(obj, "thickness");
  std::vector<double> t(k);
  if (arr.ndim() == 0) {
    for (double& x : t) x = arr.data()[0];
  } else if (arr.ndim() == 1 && static_cast<std::size_t>(arr.size()) == k) {
    for (std::size_t i = 0; i < k; ++i) t[i] = arr.data()[i];
  } else {
    throw py::value_error("thickness: expected a number or shape (" + std::to_string(k) + ",), one per polyline");
  }
  for (std::size_t i = 0; i < k; ++i)
    if (!(t[i] > 0.0) || !std::isfinite(t[i]))
      throw py::value_error("thickness: value " + std::to_string(t[i]) + " at " + std::to_string(i) +
                            " is not finite and > 0");
  return t;
}

/// Draws checked polylines: with per-vertex values when `values` holds one array per
/// polyline, with the constant 1 when it is empty; exact coverage in coverage mode.
void draw_polylines(OutType kind, py::array& result, const GridD& grid, const std::vector<ArrayD>& lines,
                    const std::vector<int>& ch, const std::vector<double>& thickness,
                    const std::vector<std::vector<double>>& values, bool coverage) {
  with_out(kind, result.mutable_data(), [&](auto* dst) {
    using Out = std::remove_pointer_t<decltype(dst)>;
    std::vector<std::unique_ptr<Out[]>> typed(values.size());  // not std::vector<bool>: no data()
    for (std::size_t i = 0; i < values.size(); ++i) {
      typed[i].reset(new Out[values[i].size() + 1]);
      for (std::size_t j = 0; j < values[i].size(); ++j) typed[i][j] = to_out<Out>(values[i][j]);
    }
    py::gil_scoped_release release;
    PolygonScratch scratch;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const std::size_t m = static_cast<std::size_t>(lines[i].shape(0));
      Out* channel = dst + grid.num_pixels() * ch[i];
      if constexpr (!std::is_same<Out, bool>::value) {
        if (coverage) {
          draw_polyline_coverage(lines[i].data(), values.empty() ? nullptr : values[i].data(), m, thickness[i], grid,
                                 1.0, channel, scratch);
          continue;
        }
      }
      if (i < typed.size())
        draw_polyline(lines[i].data(), typed[i].get(), m, thickness[i], grid, channel);
      else
        draw_polyline(lines[i].data(), m, thickness[i], grid, Out(1), channel);
    }
  });
}

py::object render_polylines_py(const py::object& polylines, const py::object& channels, const py::object& grid_,
                               const py::object& num_classes_, const py::object& thickness_, const py::object& values_,
                               const py::object& out, const py::object& dtype, const py::object& mode) {
  const std::vector<py::object> items = sequence_arg(polylines, "polylines", "(M, 2) arrays");
  std::vector<ArrayD> lines;
  lines.reserve(items.size());
  for (std::size_t i = 0; i < items.size(); ++i)
    lines.push_back(points_arg(items[i], "polylines[" + std::to_string(i) + "]"));
  const GridD& grid = grid_arg(grid_);
  const int num_classes = num_classes_arg(num_classes_);
  const std::vector<int> ch = channels_arg(channels, lines.size(), num_classes);
  const std::vector<double> thickness = thickness_arg(thickness_, lines.size());
  std::vector<std::vector<double>> values;
  if (!values_.is_none()) {
    const std::vector<py::object> vitems = sequence_arg(values_, "values", "(M,) arrays, one per polyline");
    if (vitems.size() != lines.size())
      throw py::value_error("values: expected " + std::to_string(lines.size()) + " arrays, one per polyline");
    for (std::size_t i = 0; i < vitems.size(); ++i) {
      const std::string name = "values[" + std::to_string(i) + "]";
      if (vitems[i].is_none()) throw py::type_error(name + ": expected an (M,) array, got None");
      ArrayD v = as_float64(vitems[i], name.c_str());
      if (v.ndim() != 1 || v.shape(0) != lines[i].shape(0))
        throw py::value_error(name + ": expected shape (" + std::to_string(lines[i].shape(0)) + ",), one per vertex");
      values.emplace_back(v.data(), v.data() + v.size());
    }
  }
  const bool coverage = coverage_arg(mode);
  OutType kind;
  py::array result =
      out_arg(out, dtype, grid, num_classes, values_.is_none() && !coverage ? OutType::u8 : OutType::f32, kind);
  check_coverage_kind(coverage, kind, out);
  for (std::size_t i = 0; i < values.size(); ++i)
    for (std::size_t j = 0; j < values[i].size(); ++j)
      check_value(values[i][j], kind, "values[" + std::to_string(i) + "][" + std::to_string(j) + "]", coverage);
  for (std::size_t i = 0; i < lines.size(); ++i)
    check_polyline_args(lines[i].data(), static_cast<std::size_t>(lines[i].shape(0)), thickness[i], grid,
                        "polylines[" + std::to_string(i) + "]");
  draw_polylines(kind, result, grid, lines, ch, thickness, values, coverage);
  return std::move(result);
}

py::object render_history_py(const py::object& poses_, const py::object& grid_, const py::object& channel_,
                             const py::object& num_classes_, const py::object& thickness_, const py::object& fade_,
                             const py::object& out, const py::object& mode) {
  const ArrayD poses = points_arg(poses_, "poses", true);
  const GridD& grid = grid_arg(grid_);
  const int num_classes = num_classes_arg(num_classes_);
  const std::int64_t channel = int_arg(channel_, "channel");
  if (channel < 0 || channel >= num_classes) throw py::value_error("channel: is outside [0, num_classes)");
  const std::vector<double> thickness = thickness_arg(thickness_, 1);
  if (!(PyBool_Check(fade_.ptr()) || py::isinstance(fade_, py::module_::import("numpy").attr("bool_"))))
    throw py::type_error("fade: expected a bool");
  const bool fade = fade_.cast<bool>();
  const bool coverage = coverage_arg(mode);
  OutType kind;
  py::array result = out_arg(out, py::none(), grid, num_classes, OutType::f32, kind);
  check_coverage_kind(coverage, kind, out);
  if (fade && !coverage && (kind == OutType::u8 || kind == OutType::boolean))
    throw py::type_error("out: fade=True needs a float32 or float64 array (use fade=False for uint8 or bool)");
  const std::size_t n = static_cast<std::size_t>(poses.shape(0));
  check_polyline_args(poses.data(), n, thickness[0], grid, "poses");
  std::vector<std::vector<double>> values;
  if (fade) {
    values.emplace_back(n);
    history_fade_values(n, values[0].data());
  }
  draw_polylines(kind, result, grid, {poses}, {static_cast<int>(channel)}, thickness, values, coverage);
  return std::move(result);
}

}  // namespace

void bind_layers(py::module_& m) {
  m.def("render_polygons", &render_polygons_py, py::arg("polygons"), py::arg("channels"), py::arg("grid"),
        py::arg("num_classes"), py::arg("value") = py::float_(1.0), py::arg("out") = py::none(),
        py::arg("dtype") = py::none(), py::arg("mode") = "binary",
        "Fill simple polygons (map layers: road areas, crosswalks) into a (num_classes, H, W) array.\n\n"
        "polygons: a list of K (M_i, 2) arrays of plan (X, Y) vertices in metres, convex or concave,\n"
        "either orientation, implicitly closed (repeating the first vertex is harmless), finite.\n"
        "channels: (K,) integer channel ids in [0, num_classes). grid: a PlanGrid.\n"
        "value: the number drawn (default 1); uint8 stores round(value), which must lie in [0, 255],\n"
        "bool stores value != 0. dtype: uint8 (the default in binary mode), bool, float32 (the\n"
        "default in coverage mode) or float64.\n"
        "out: optional C-contiguous writable (num_classes, H, W) array of a supported dtype. It is\n"
        "drawn into, NOT zeroed, so layers compose with render()'s output; it is returned. Without\n"
        "out a zeroed array is created.\n\n"
        "A pixel is drawn when its centre lies inside the polygon; a centre exactly on an edge follows\n"
        "the top-left rule (left and top edges in, right and bottom edges out), as for boxes.\n"
        "Polygons with fewer than 3 vertices or no area draw nothing. Pixels are composited by max:\n"
        "pixel = max(pixel, value).\n"
        "mode='coverage': pixel = max(pixel, value * a), a the exact fraction of the pixel's area inside\n"
        "the polygon (float32, float64; uint8 stores round(255 * value * a), value in [0, 1]; bool is\n"
        "rejected).\n\n"
        "The GIL is released while drawing. Bad input raises ValueError or\n"
        "TypeError naming the argument before anything is written.");
  m.def("render_polylines", &render_polylines_py, py::arg("polylines"), py::arg("channels"), py::arg("grid"),
        py::arg("num_classes"), py::arg("thickness"), py::arg("values") = py::none(), py::arg("out") = py::none(),
        py::arg("dtype") = py::none(), py::arg("mode") = "binary",
        "Draw polylines of a given thickness (map layers: lane lines) into a (num_classes, H, W) array.\n\n"
        "polylines: a list of K (M_i, 2) arrays of plan (X, Y) vertices in metres, finite.\n"
        "channels: (K,) integer channel ids in [0, num_classes). grid: a PlanGrid.\n"
        "thickness: the line width in metres, > 0: one number, or (K,) one per polyline.\n"
        "values: None (every polyline drawn with 1) or a list of K (M_i,) arrays, one value per vertex:\n"
        "segment j of polyline i gets max(values[i][j], values[i][j + 1]). uint8 stores round(value),\n"
        "which must lie in [0, 255]; bool stores value != 0.\n"
        "dtype: uint8 (the default without values in binary mode), bool, float32 (the default with\n"
        "values or in coverage mode) or float64. out: optional C-contiguous writable (num_classes, H, W) array of a "
        "supported dtype.\n"
        "It is drawn into, NOT zeroed, so layers compose with render()'s output; it is returned.\n"
        "Without out a zeroed array is created.\n\n"
        "A polyline is the union of its segments' rectangles with square caps: segment (p, q) is the\n"
        "box of width thickness around the segment extended by thickness / 2 beyond p and q, which\n"
        "closes every joint. A pixel is drawn when its centre lies in one (top-left rule on edges).\n"
        "Zero-length segments are skipped; a polyline of a single point (or all points equal) draws\n"
        "an axis-aligned square of side thickness. Pixels are composited by max.\n"
        "mode='coverage': pixel = max over segments of value * a, a the exact fraction of the pixel's\n"
        "area inside that segment's rectangle (at a joint, the larger of two overlapping coverages,\n"
        "not their union's); dtypes as for render_polygons.\n\n"
        "The GIL is released while drawing. Bad input raises ValueError or TypeError naming the\n"
        "argument before anything is written.");
  m.def("render_history", &render_history_py, py::arg("poses"), py::arg("grid"), py::arg("channel"),
        py::arg("num_classes"), py::arg("thickness"), py::arg("fade") = true, py::arg("out") = py::none(),
        py::arg("mode") = "binary",
        "Draw the ego's history, past poses as a polyline, into channel `channel` of a\n"
        "(num_classes, H, W) array.\n\n"
        "poses: (T, 2) of plan (X, Y) or (T, 3) of (X, Y, yaw) in the ego frame (yaw is ignored; turned\n"
        "by grid.ego_heading), oldest first, newest last, finite. grid: a PlanGrid. channel: in [0, num_classes).\n"
        "thickness: the line width in metres, > 0.\n"
        "fade=True: pose i of T gets the value (i + 1) / T, 1 at the newest decreasing linearly to\n"
        "1 / T at the oldest, and segment i (poses i, i + 1) the value of its newer pose, (i + 2) / T;\n"
        "a single pose draws a square with value 1. fade=False draws every segment with 1.\n"
        "out: optional C-contiguous writable (num_classes, H, W) array (float32 or float64 when fading\n"
        "in binary mode; uint8 and bool only with fade=False). It is drawn into, NOT zeroed, by max;\n"
        "it is returned. Without out a zeroed float32 array is created.\n\n"
        "The line is drawn as render_polylines draws one: square caps, centre rule, top-left rule;\n"
        "mode='coverage' as there (uint8 then stores round(255 * value * coverage), fading included).\n"
        "The GIL is released while drawing. Bad input raises ValueError or TypeError naming the\n"
        "argument before anything is written.");
}

}  // namespace planview::bindings
