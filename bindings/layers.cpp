// Bindings of raster/layers.hpp (with raster/polygon.hpp and raster/polyline.hpp):
// pv.render_polygons, pv.render_polylines and pv.render_history (map layers and the
// ego history).
//
// These draw into `out` without zeroing it, so layers compose with pv.render's output;
// without `out` a zeroed array is created. A layer arrives as a list of (M_i, 2) arrays
// or as one flat (M, 2) array with offsets; a list is packed into the flat layout, so
// both take the same C++ path. Python-level arguments are converted and checked with the
// GIL held; the C++ functions check the rest (vertices, the moved vertices) before they
// write anything, with the GIL released.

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
#include "fastcall.hpp"
#include "planview/detail/ids.hpp"
#include "planview/grid.hpp"
#include "planview/raster/layers.hpp"
#include "planview/raster/polygon.hpp"
#include "planview/raster/polyline.hpp"
#include "planview/views.hpp"

namespace planview::bindings {

namespace {

using GridD = PlanGrid<double>;
using ArrayD = py::array_t<double, py::array::c_style>;
using ArrayI64 = py::array_t<std::int64_t, py::array::c_style>;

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

/// A layer's shapes in the flat layout: shape i is rows offsets[i] .. offsets[i + 1] of
/// the (M, 2) vertices. Either views the caller's arrays or owns a packed copy of a list.
struct Shapes {
  py::object vertices_array;            // the flat (M, 2) float64 argument, when given so (a default
  py::object offsets_array;             // array_t would allocate an empty numpy array on every call)
  std::vector<double> packed_vertices;  // a list of arrays, packed
  std::vector<std::int64_t> packed_offsets;
  const double* xy = nullptr;
  const std::int64_t* offsets = nullptr;
  std::size_t count = 0;
  std::int64_t vertices = 0;
};

/// offsets: a (P + 1,) integer array starting at 0, never decreasing, ending at the
/// number of vertices m.
ArrayI64 offsets_arg(const py::object& obj, std::int64_t m) {
  if (obj.is_none()) throw py::type_error("offsets: expected an integer array");
  ArrayI64 offsets = py::reinterpret_borrow<ArrayI64>(obj);  // only read when it is one (a default would allocate)
  if (is_native_array<std::int64_t>(obj)) {                  // the common case: no conversion
    if (offsets.ndim() != 1 || offsets.size() < 1)
      throw py::value_error("offsets: expected shape (P + 1,) with P >= 0");
  } else {
    py::array arr = py::array::ensure(obj);
    if (!arr) {
      PyErr_Clear();
      throw py::type_error("offsets: expected an integer array");
    }
    const char kind = arr.dtype().kind();
    const bool empty_list = arr.size() == 0 && kind == 'f';  // [] arrives as float64
    if (kind != 'i' && kind != 'u' && !empty_list)
      throw py::type_error("offsets: expected integers, got dtype " + std::string(py::str(arr.dtype())));
    if (arr.ndim() != 1 || arr.size() < 1) throw py::value_error("offsets: expected shape (P + 1,) with P >= 0");
    // A uint64 above INT64_MAX wraps to a negative number here, which the order checks refuse.
    offsets = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
  }
  const std::int64_t* o = offsets.data();
  const py::ssize_t n = offsets.size();
  if (o[0] != 0) throw py::value_error("offsets: must start at 0, got " + std::to_string(o[0]));
  for (py::ssize_t i = 1; i < n; ++i)
    if (o[i] < o[i - 1])
      throw py::value_error("offsets: decreases at " + std::to_string(i) + " (must be non-decreasing)");
  if (o[n - 1] != m)
    throw py::value_error("offsets: ends at " + std::to_string(o[n - 1]) + ", not at the number of vertices " +
                          std::to_string(m));
  return offsets;
}

/// The shapes argument: a list of (M_i, 2) arrays (offsets None), packed into one flat
/// array; or, with offsets, one flat (M, 2) array, used in place when it is C-contiguous
/// float64.
Shapes shapes_arg(const py::object& obj, const py::object& offsets, const char* name) {
  Shapes s;
  if (offsets.is_none()) {
    const std::vector<py::object> items = sequence_arg(obj, name, "(M, 2) arrays");
    s.packed_offsets.reserve(items.size() + 1);
    s.packed_offsets.push_back(0);
    for (std::size_t i = 0; i < items.size(); ++i) {
      bool native = false;  // C-contiguous float64 (M, 2): used as it is, no name to build
      if (is_native_array<double>(items[i])) {
        const auto a = py::reinterpret_borrow<py::array>(items[i]);
        native = a.ndim() == 2 && a.shape(1) == 2;
      }
      const ArrayD xy = native ? py::reinterpret_borrow<ArrayD>(items[i])
                               : points_arg(items[i], std::string(name) + "[" + std::to_string(i) + "]");
      s.packed_vertices.insert(s.packed_vertices.end(), xy.data(), xy.data() + xy.size());
      s.packed_offsets.push_back(s.packed_offsets.back() + xy.shape(0));
    }
    s.xy = s.packed_vertices.data();
    s.offsets = s.packed_offsets.data();
    s.count = items.size();
    s.vertices = s.packed_offsets.back();
    return s;
  }
  if (obj.is_none()) throw py::type_error(std::string(name) + ": expected an (M, 2) array of vertices, got None");
  ArrayD vertices = is_native_array<double>(obj) ? py::reinterpret_borrow<ArrayD>(obj)  // no conversion
                                                 : as_float64(obj, name);
  if (vertices.ndim() == 1 && vertices.size() == 0) vertices = ArrayD(std::vector<py::ssize_t>{0, 2});
  if (vertices.ndim() != 2 || vertices.shape(1) != 2)
    throw py::value_error(std::string(name) + ": expected shape (M, 2) of (X, Y) with offsets");
  s.vertices = vertices.shape(0);
  ArrayI64 offs = offsets_arg(offsets, s.vertices);
  s.xy = vertices.data();
  s.offsets = offs.data();
  s.count = static_cast<std::size_t>(offs.size() - 1);
  s.vertices_array = std::move(vertices);
  s.offsets_array = std::move(offs);
  return s;
}

/// k channel ids in [0, num_classes): one integer (or 0-d integer array) for all shapes,
/// or an integer sequence or array of k.
std::vector<int> channels_arg(const py::object& obj, std::size_t k, int num_classes) {
  if (PyLong_CheckExact(obj.ptr())) {  // the common case of one channel: no numpy array
    const std::int64_t c = int_arg(obj, "channels");
    if (c < 0 || c >= num_classes)
      throw py::value_error("channels: id " + std::to_string(c) + " is outside [0, num_classes)");
    return std::vector<int>(k, static_cast<int>(c));
  }
  py::array arr = py::array::ensure(obj);
  if (obj.is_none() || !arr) {
    PyErr_Clear();
    throw py::type_error("channels: expected an integer or an integer array");
  }
  const char kind = arr.dtype().kind();
  const bool empty_list = arr.size() == 0 && kind == 'f';
  if (kind != 'i' && kind != 'u' && !empty_list)
    throw py::type_error("channels: expected integers, got dtype " + std::string(py::str(arr.dtype())));
  const bool one_for_all = arr.ndim() == 0;
  if (!one_for_all && (arr.ndim() != 1 || static_cast<std::size_t>(arr.size()) != k))
    throw py::value_error("channels: expected shape (" + std::to_string(k) + ",), one per shape, or one integer");
  std::vector<int> ids(k);
  auto checked = [&](auto c, std::size_t i) {
    if (!detail::id_in_range(c, std::uint64_t(num_classes)))
      throw py::value_error("channels: id " + std::to_string(c) + (one_for_all ? "" : " at " + std::to_string(i)) +
                            " is outside [0, num_classes)");
    return static_cast<int>(c);
  };
  auto read = [&](const auto* data) {
    if (one_for_all) {
      ids.assign(k, checked(data[0], 0));  // checked even without shapes
      return;
    }
    for (std::size_t i = 0; i < k; ++i) ids[i] = checked(data[i], i);
  };
  if (kind == 'u')
    read(py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(arr).data());
  else
    read(py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr).data());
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

/// mode='binary' (false, also when absent) or 'coverage' (true).
bool coverage_arg(py::handle mode) { return mode && choice_arg(mode.ptr(), "mode", "binary", "coverage") == 1; }

/// combine='sum' (also when absent) or 'max', checked in binary mode too, where both draw the same.
CoverageCombine combine_arg(py::handle combine) {
  if (!combine) return CoverageCombine::sum;
  return choice_arg(combine.ptr(), "combine", "sum", "max") == 0 ? CoverageCombine::sum : CoverageCombine::max;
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

py::object render_polygons_py(const py::object& polygons, const py::object& channels, py::handle grid_,
                              const py::object& num_classes_, py::handle value_, const py::object& out,
                              const py::object& dtype, py::handle mode, py::handle combine_, const py::object& offsets,
                              py::handle ego_pose) {
  const Shapes shapes = shapes_arg(polygons, offsets, "polygons");
  const GridD& grid = grid_arg(grid_);
  const int num_classes = num_classes_arg(num_classes_);
  const std::vector<int> ch = channels_arg(channels, shapes.count, num_classes);
  const double value = value_ ? real_arg(value_, "value") : 1.0;
  const bool coverage = coverage_arg(mode);
  const CoverageCombine combine = combine_arg(combine_);
  EgoPose<double> pose;
  const EgoPose<double>* pose_ptr = ego_pose_arg(ego_pose, pose) ? &pose : nullptr;
  OutType kind;
  py::array result = out_arg(out, dtype, grid, num_classes, coverage ? OutType::f32 : OutType::u8, kind);
  check_coverage_kind(coverage, kind, out);
  check_value(value, kind, "value", coverage);
  with_out(kind, result.mutable_data(), [&](auto* dst) {
    using Out = std::remove_pointer_t<decltype(dst)>;
    py::gil_scoped_release release;  // the C++ checks run first; std::invalid_argument becomes ValueError
    LayerScratch<double> scratch;
    if constexpr (!std::is_same<Out, bool>::value) {
      if (coverage) {
        fill_polygons_coverage(shapes.xy, shapes.offsets, shapes.count, ch.data(), grid, num_classes, value, dst,
                               combine, pose_ptr, scratch);
        return;
      }
    }
    fill_polygons(shapes.xy, shapes.offsets, shapes.count, ch.data(), grid, num_classes, to_out<Out>(value), dst,
                  pose_ptr, scratch);
  });
  return std::move(result);
}

/// thickness: one number for all k polylines, or (k,) of them; each finite and > 0.
std::vector<double> thickness_arg(const py::object& obj, std::size_t k) {
  if (obj.is_none() || PyBool_Check(obj.ptr())) throw py::type_error("thickness: expected a number or an array");
  if (PyFloat_CheckExact(obj.ptr())) {  // the common case: no numpy array
    const double x = PyFloat_AS_DOUBLE(obj.ptr());
    if (!(x > 0.0) || !std::isfinite(x))
      throw py::value_error("thickness: value " + std::to_string(x) + " is not finite and > 0");
    return std::vector<double>(k, x);
  }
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

/// values of render_polylines: None (empty), a flat (M,) array with offsets, or a list of
/// (M_i,) arrays, one per polyline, packed in the flat layout.
std::vector<double> polyline_values_arg(const py::object& obj, const Shapes& shapes, bool flat) {
  std::vector<double> values;
  if (obj.is_none()) return values;
  if (flat) {
    const ArrayD v = as_float64(obj, "values");
    if (v.ndim() != 1 || v.shape(0) != shapes.vertices)
      throw py::value_error("values: expected shape (" + std::to_string(shapes.vertices) + ",), one per vertex");
    return std::vector<double>(v.data(), v.data() + v.size());
  }
  const std::vector<py::object> items = sequence_arg(obj, "values", "(M,) arrays, one per polyline");
  if (items.size() != shapes.count)
    throw py::value_error("values: expected " + std::to_string(shapes.count) + " arrays, one per polyline");
  values.reserve(static_cast<std::size_t>(shapes.vertices));
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string name = "values[" + std::to_string(i) + "]";
    if (items[i].is_none()) throw py::type_error(name + ": expected an (M,) array, got None");
    const ArrayD v = as_float64(items[i], name.c_str());
    const std::int64_t m = shapes.offsets[i + 1] - shapes.offsets[i];
    if (v.ndim() != 1 || v.shape(0) != m)
      throw py::value_error(name + ": expected shape (" + std::to_string(m) + ",), one per vertex");
    values.insert(values.end(), v.data(), v.data() + v.size());
  }
  return values;
}

/// The name of flat value k in messages: values[k] with offsets, values[i][j] for a list.
std::string value_name(const Shapes& shapes, std::size_t k, bool flat) {
  if (flat) return "values[" + std::to_string(k) + "]";
  std::size_t i = 0;
  while (static_cast<std::int64_t>(k) >= shapes.offsets[i + 1]) ++i;
  return "values[" + std::to_string(i) + "][" + std::to_string(static_cast<std::int64_t>(k) - shapes.offsets[i]) + "]";
}

py::object render_polylines_py(const py::object& polylines, const py::object& channels, py::handle grid_,
                               const py::object& num_classes_, const py::object& thickness_, const py::object& values_,
                               const py::object& out, const py::object& dtype, py::handle mode, py::handle combine_,
                               const py::object& offsets, py::handle ego_pose) {
  const Shapes shapes = shapes_arg(polylines, offsets, "polylines");
  const GridD& grid = grid_arg(grid_);
  const int num_classes = num_classes_arg(num_classes_);
  const std::vector<int> ch = channels_arg(channels, shapes.count, num_classes);
  const std::vector<double> thickness = thickness_arg(thickness_, shapes.count);
  const bool flat = !offsets.is_none();
  const std::vector<double> values = polyline_values_arg(values_, shapes, flat);
  const bool coverage = coverage_arg(mode);
  const CoverageCombine combine = combine_arg(combine_);
  EgoPose<double> pose;
  const EgoPose<double>* pose_ptr = ego_pose_arg(ego_pose, pose) ? &pose : nullptr;
  OutType kind;
  py::array result =
      out_arg(out, dtype, grid, num_classes, values_.is_none() && !coverage ? OutType::u8 : OutType::f32, kind);
  check_coverage_kind(coverage, kind, out);
  for (std::size_t k = 0; k < values.size(); ++k) check_value(values[k], kind, value_name(shapes, k, flat), coverage);
  with_out(kind, result.mutable_data(), [&](auto* dst) {
    using Out = std::remove_pointer_t<decltype(dst)>;
    std::unique_ptr<Out[]> typed;  // binary mode: the values in the output's type
    if (!values.empty() && !coverage) {
      typed.reset(new Out[values.size()]);
      for (std::size_t k = 0; k < values.size(); ++k) typed[k] = to_out<Out>(values[k]);
    }
    py::gil_scoped_release release;
    LayerScratch<double> scratch;
    if constexpr (!std::is_same<Out, bool>::value) {
      if (coverage) {
        draw_polylines_coverage(shapes.xy, shapes.offsets, shapes.count, ch.data(), thickness.data(),
                                values.empty() ? nullptr : values.data(), grid, num_classes, 1.0, dst, combine,
                                pose_ptr, scratch);
        return;
      }
    }
    draw_polylines(shapes.xy, shapes.offsets, shapes.count, ch.data(), thickness.data(),
                   static_cast<const Out*>(typed.get()), grid, num_classes, Out(1), dst, pose_ptr, scratch);
  });
  return std::move(result);
}

py::object render_history_py(const py::object& poses_, py::handle grid_, const py::object& channel_,
                             const py::object& num_classes_, const py::object& thickness_, py::handle fade_,
                             const py::object& out, py::handle mode, py::handle ego_pose) {
  const ArrayD poses = points_arg(poses_, "poses", true);
  const GridD& grid = grid_arg(grid_);
  const int num_classes = num_classes_arg(num_classes_);
  const std::int64_t channel = int_arg(channel_, "channel");
  if (channel < 0 || channel >= num_classes) throw py::value_error("channel: is outside [0, num_classes)");
  const double thickness = thickness_arg(thickness_, 1)[0];
  // numpy.bool_, looked up once (and never released: the module lives as long as the process)
  static const py::handle numpy_bool = py::object(py::module_::import("numpy").attr("bool_")).release();
  if (fade_ && !(PyBool_Check(fade_.ptr()) || py::isinstance(fade_, numpy_bool)))
    throw py::type_error("fade: expected a bool");
  const bool fade = !fade_ || fade_.cast<bool>();
  const bool coverage = coverage_arg(mode);
  EgoPose<double> pose;
  const bool posed = ego_pose_arg(ego_pose, pose);
  OutType kind;
  py::array result = out_arg(out, py::none(), grid, num_classes, OutType::f32, kind);
  check_coverage_kind(coverage, kind, out);
  if (fade && !coverage && (kind == OutType::u8 || kind == OutType::boolean))
    throw py::type_error("out: fade=True needs a float32 or float64 array (use fade=False for uint8 or bool)");
  const std::size_t n = static_cast<std::size_t>(poses.shape(0));
  check_polyline_args(poses.data(), n, thickness, grid, "poses");
  std::vector<double> values;
  if (fade) {
    values.resize(n);
    history_fade_values(n, values.data());
  }
  with_out(kind, result.mutable_data(), [&](auto* dst) {
    using Out = std::remove_pointer_t<decltype(dst)>;
    std::unique_ptr<Out[]> typed(new Out[n + 1]);  // binary mode: the values in the output's type
    for (std::size_t k = 0; k < values.size(); ++k) typed[k] = to_out<Out>(values[k]);
    py::gil_scoped_release release;
    // With a pose, the poses move into the grid's frame in one motion, and are drawn on the grid
    // with heading 0.
    const GridD drawn = posed ? detail::heading_free(grid) : grid;
    std::vector<double> moved;
    const double* xy = poses.data();
    if (posed) {
      moved.resize(2 * n);
      RigidTransform<double>::world_to_grid(pose, grid.ego_heading).apply_points(xy, n, moved.data());
      xy = moved.data();
      check_polyline_args(xy, n, thickness, drawn, "poses");
    }
    Out* plane = dst + grid.num_pixels() * channel;
    if constexpr (!std::is_same<Out, bool>::value) {
      if (coverage) {
        PolygonScratch scratch;
        draw_polyline_coverage(xy, fade ? values.data() : nullptr, n, thickness, drawn, 1.0, plane, scratch);
        return;
      }
    }
    if (fade)
      draw_polyline(xy, static_cast<const Out*>(typed.get()), n, thickness, drawn, plane);
    else
      draw_polyline(xy, n, thickness, drawn, Out(1), plane);
  });
  return std::move(result);
}

// --- the fast calling convention (fastcall.hpp) ----------------------------------

PyObject* render_polygons_fastcall(PyObject*, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"polygons", "channels", "grid",    "num_classes", "value",   "out",
                                        "dtype",    "mode",     "combine", "offsets",     "ego_pose"};
    PyObject* a[11];
    parse_arguments("render_polygons", names, 4, 11, args, nargs, kwnames, a);
    return render_polygons_py(optional_arg(a[0]), optional_arg(a[1]), a[2], optional_arg(a[3]), a[4],
                              optional_arg(a[5]), optional_arg(a[6]), a[7], a[8], optional_arg(a[9]), a[10]);
  });
}

PyObject* render_polylines_fastcall(PyObject*, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"polylines", "channels", "grid", "num_classes", "thickness", "values",
                                        "out",       "dtype",    "mode", "combine",     "offsets",   "ego_pose"};
    PyObject* a[12];
    parse_arguments("render_polylines", names, 5, 12, args, nargs, kwnames, a);
    return render_polylines_py(optional_arg(a[0]), optional_arg(a[1]), a[2], optional_arg(a[3]), optional_arg(a[4]),
                               optional_arg(a[5]), optional_arg(a[6]), optional_arg(a[7]), a[8], a[9],
                               optional_arg(a[10]), a[11]);
  });
}

PyObject* render_history_fastcall(PyObject*, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"poses", "grid", "channel", "num_classes", "thickness",
                                        "fade",  "out",  "mode",    "ego_pose"};
    PyObject* a[9];
    parse_arguments("render_history", names, 5, 9, args, nargs, kwnames, a);
    return render_history_py(optional_arg(a[0]), a[1], optional_arg(a[2]), optional_arg(a[3]), optional_arg(a[4]), a[5],
                             optional_arg(a[6]), a[7], a[8]);
  });
}

PyMethodDef layer_methods[] = {
    {"render_polygons", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&render_polygons_fastcall)),
     METH_FASTCALL | METH_KEYWORDS,
     "render_polygons(polygons, channels, grid, num_classes, value=1.0,"
     " out=None, dtype=None, mode='binary', combine='sum', offsets=None, ego_pose=None)"
     "\n--\n\n"
     "Fill simple polygons (map layers: road areas, crosswalks) into a (num_classes, H, W) array.\n\n"
     "polygons: a list of P (M_i, 2) arrays of plan (X, Y) vertices in metres; or, with offsets, one\n"
     "flat (M, 2) array of all vertices (no per-polygon Python objects), polygon i being rows\n"
     "offsets[i] .. offsets[i + 1] - 1. Convex or concave, either orientation, implicitly closed\n"
     "(repeating the first vertex is harmless), finite.\n"
     "offsets: None, or a (P + 1,) integer array: offsets[0] == 0, non-decreasing, offsets[-1] == M.\n"
     "channels: (P,) integer channel ids in [0, num_classes), or one integer for every polygon.\n"
     "grid: a PlanGrid.\n"
     "value: the number drawn (default 1); uint8 stores round(value), which must lie in [0, 255],\n"
     "bool stores value != 0. dtype: uint8 (the default in binary mode), bool, float32 (the\n"
     "default in coverage mode) or float64.\n"
     "out: optional C-contiguous writable (num_classes, H, W) array of a supported dtype. It is\n"
     "drawn into, NOT zeroed, so layers compose with render()'s output; it is returned. Without\n"
     "out a zeroed array is created.\n"
     "ego_pose: None (vertices in the ego frame), or (x, y, psi), the ego's pose in the world frame\n"
     "of the vertices: they are taken to the ego frame, p -> R(-psi) (p - (x, y)) (as\n"
     "world_points_to_ego), and turned by grid.ego_heading, in one rigid motion in C++.\n\n"
     "A pixel is drawn when its centre lies inside the polygon; a centre exactly on an edge follows\n"
     "the top-left rule (left and top edges in, right and bottom edges out), as for boxes.\n"
     "Polygons with fewer than 3 vertices or no area draw nothing. Pixels are composited by max:\n"
     "pixel = max(pixel, value), whatever combine says (it is still checked).\n"
     "mode='coverage': a the exact fraction of the pixel's area inside the polygon (float32,\n"
     "float64; uint8 stores round(255 * value * a), value in [0, 1]; bool is rejected), composited\n"
     "by combine='sum' (the default): pixel = min(1, pixel + value * a) (uint8:\n"
     "min(255, pixel + round(255 * value * a))), exact for polygons that tile without overlapping,\n"
     "so polygons sharing an edge inside a pixel give the union's coverage there; it never lowers a\n"
     "pixel (one already above 1 keeps its value). combine='max': pixel = max(pixel, value * a).\n\n"
     "The GIL is released while drawing. Bad input raises ValueError or\n"
     "TypeError naming the argument before anything is written."},
    {"render_polylines", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&render_polylines_fastcall)),
     METH_FASTCALL | METH_KEYWORDS,
     "render_polylines(polylines, channels, grid, num_classes, thickness, values=None,"
     " out=None, dtype=None, mode='binary', combine='sum', offsets=None, ego_pose=None)"
     "\n--\n\n"
     "Draw polylines of a given thickness (map layers: lane lines) into a (num_classes, H, W) array.\n\n"
     "polylines: a list of P (M_i, 2) arrays of plan (X, Y) vertices in metres, finite; or, with\n"
     "offsets, one flat (M, 2) array of all vertices, polyline i being rows offsets[i] ..\n"
     "offsets[i + 1] - 1 (offsets as for render_polygons).\n"
     "channels: (P,) integer channel ids in [0, num_classes), or one integer for every polyline.\n"
     "grid: a PlanGrid.\n"
     "thickness: the line width in metres, > 0: one number, or (P,) one per polyline.\n"
     "values: None (every polyline drawn with 1), a list of P (M_i,) arrays, or with offsets one flat\n"
     "(M,) array: one value per vertex, segment j of polyline i getting the larger of its two\n"
     "vertices' values. uint8 stores round(value), which must lie in [0, 255] ([0, 1] in coverage\n"
     "mode); bool stores value != 0.\n"
     "dtype: uint8 (the default without values in binary mode), bool, float32 (the default with\n"
     "values or in coverage mode) or float64. out: optional C-contiguous writable (num_classes, H, W)\n"
     "array of a supported dtype. It is drawn into, NOT zeroed, so layers compose with render()'s\n"
     "output; it is returned. Without out a zeroed array is created.\n"
     "ego_pose: None, or the ego's world pose (x, y, psi), as for render_polygons.\n\n"
     "A polyline is the union of its segments' rectangles with square caps: segment (p, q) is the\n"
     "box of width thickness around the segment extended by thickness / 2 beyond p and q, which\n"
     "closes every joint. A pixel is drawn when its centre lies in one (top-left rule on edges).\n"
     "Zero-length segments are skipped; a polyline of a single point (or all points equal) draws\n"
     "an axis-aligned square of side thickness. Pixels are composited by max, whatever combine says.\n"
     "mode='coverage': within one polyline a pixel takes b, the largest of value * a over its\n"
     "segments (a the exact fraction of the pixel's area inside that segment's rectangle: at a\n"
     "joint the larger of two overlapping coverages, never their sum), and b is composited by\n"
     "combine='sum' (the default): pixel = min(1, pixel + b) (uint8: min(255, pixel + round(255 b))),\n"
     "so different polylines add, saturating; or combine='max': pixel = max(pixel, b). dtypes as\n"
     "for render_polygons.\n\n"
     "The GIL is released while drawing. Bad input raises ValueError or TypeError naming the\n"
     "argument before anything is written."},
    {"render_history", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&render_history_fastcall)),
     METH_FASTCALL | METH_KEYWORDS,
     "render_history(poses, grid, channel, num_classes, thickness, fade=True,"
     " out=None, mode='binary', ego_pose=None)"
     "\n--\n\n"
     "Draw the ego's history, past poses as a polyline, into channel `channel` of a\n"
     "(num_classes, H, W) array.\n\n"
     "poses: (T, 2) of plan (X, Y) or (T, 3) of (X, Y, yaw) (yaw is ignored), in the ego frame, or\n"
     "in the world frame when ego_pose (x, y, psi) is given (taken to the ego frame in C++, as for\n"
     "render_polygons); turned by grid.ego_heading; oldest first, newest last, finite. grid: a\n"
     "PlanGrid. channel: in [0, num_classes). thickness: the line width in metres, > 0.\n"
     "fade=True: pose i of T gets the value (i + 1) / T, 1 at the newest decreasing linearly to\n"
     "1 / T at the oldest, and segment i (poses i, i + 1) the value of its newer pose, (i + 2) / T;\n"
     "a single pose draws a square with value 1. fade=False draws every segment with 1.\n"
     "out: optional C-contiguous writable (num_classes, H, W) array (float32 or float64 when fading\n"
     "in binary mode; uint8 and bool only with fade=False). It is drawn into, NOT zeroed, by max;\n"
     "it is returned. Without out a zeroed float32 array is created.\n\n"
     "The line is drawn as render_polylines draws one: square caps, centre rule, top-left rule;\n"
     "mode='coverage' as there, composited by max (uint8 then stores round(255 * value * coverage),\n"
     "fading included). The GIL is released while drawing. Bad input raises ValueError or\n"
     "TypeError naming the argument before anything is written."},
    {nullptr, nullptr, 0, nullptr}};

}  // namespace

void bind_layers(py::module_& m) { add_fast_methods(m, layer_methods); }

}  // namespace planview::bindings
