// Bindings of raster/: pv.render, pv.render_batch and the SIMD backend switch.
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "arguments.hpp"
#include "common.hpp"
#include "fastcall.hpp"
#include "planview/grid.hpp"
#include "planview/raster/batch.hpp"
#include "planview/raster/coverage.hpp"
#include "planview/raster/coverage_batch.hpp"
#include "planview/raster/dispatch.hpp"
#include "planview/raster/render.hpp"
#include "planview/raster/values.hpp"
#include "planview/views.hpp"

namespace planview::bindings {

namespace {

using GridD = PlanGrid<double>;
using ArrayD = py::array_t<double, py::array::c_style>;

inline int PyArray_NDIM_(const py::handle& h) { return py::reinterpret_borrow<py::array>(h).ndim(); }
inline py::ssize_t PyArray_DIM0_(const py::handle& h) { return py::reinterpret_borrow<py::array>(h).shape(0); }

/// An (N, 5) float64 box array; an empty sequence counts as zero boxes.
ArrayD convert_boxes(const py::handle& boxes) {
  if (is_native_array<double>(boxes)) {  // the common case, no conversion
    ArrayD arr = py::reinterpret_borrow<ArrayD>(boxes);
    if (arr.ndim() == 2 && arr.shape(1) == 5) return arr;
  }
  ArrayD arr = as_float64(boxes, "boxes");
  if (arr.ndim() == 1 && arr.size() == 0) return ArrayD(std::vector<py::ssize_t>{0, 5});
  if (arr.ndim() != 2 || arr.shape(1) != 5)
    throw py::value_error("boxes: expected shape (N, 5) of (x, y, yaw, length, width)");
  return arr;
}

/// A 1-D integer array of n entries, C-contiguous int32 or int64 (other integer
/// types are converted; int32 and int64 cross without a copy). Values are checked
/// in C++ before anything is written.
py::array convert_ids(const py::handle& obj, std::size_t n, const char* name) {
  if ((is_native_array<std::int64_t>(obj) || is_native_array<std::int32_t>(obj)) && PyArray_NDIM_(obj) == 1 &&
      static_cast<std::size_t>(PyArray_DIM0_(obj)) == n)
    return py::reinterpret_borrow<py::array>(obj);  // the common case, no conversion
  py::array arr = py::array::ensure(obj);
  if (!arr) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + ": expected an integer array");
  }
  const char kind = arr.dtype().kind();
  const bool empty_list = arr.size() == 0 && kind == 'f';  // [] arrives as float64
  if (kind != 'i' && kind != 'u' && !empty_list)
    throw py::type_error(std::string(name) + ": expected integers, got dtype " + std::string(py::str(arr.dtype())));
  if (arr.ndim() > 1 || static_cast<std::size_t>(arr.size()) != n)
    throw py::value_error(std::string(name) + ": expected shape (" + std::to_string(n) + ",), one per box");
  if (kind == 'u' && arr.dtype().itemsize() == 8) {
    // uint64 above int64's range would wrap; reject it here.
    auto u = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
    for (py::ssize_t i = 0; i < u.size(); ++i)
      if (u.data()[i] > static_cast<std::uint64_t>(INT64_MAX))
        throw py::value_error(std::string(name) + ": value at " + std::to_string(i) + " is out of range");
  }
  if (kind == 'i' && arr.dtype().itemsize() == 4)
    return py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>::ensure(arr);
  return py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
}

/// Calls f with typed pointers: Out* for the output, Class* for the ids.
template <typename F>
void with_types(OutType type, const py::array& ids, void* out, F&& f) {
  auto with_out = [&](auto* ids_ptr) {
    switch (type) {
      case OutType::u8:
        return f(ids_ptr, static_cast<std::uint8_t*>(out));
      case OutType::boolean:
        return f(ids_ptr, static_cast<bool*>(out));
      case OutType::f32:
        return f(ids_ptr, static_cast<float*>(out));
      case OutType::f64:
        return f(ids_ptr, static_cast<double*>(out));
    }
  };
  if (ids.dtype().itemsize() == 4)
    with_out(static_cast<const std::int32_t*>(ids.data()));
  else
    with_out(static_cast<const std::int64_t*>(ids.data()));
}

/// The combine option: how boxes of one class composite. Which names are allowed
/// depends on the mode and on whether values are given (see render's docstring).
enum class Combine { unset, sum, max, overwrite };

Combine combine_arg(PyObject* obj) {
  if (!obj || obj == Py_None) return Combine::unset;
  if (!PyUnicode_Check(obj)) throw py::type_error("combine: expected 'sum', 'max' or 'overwrite'");
  if (PyUnicode_CompareWithASCIIString(obj, "sum") == 0) return Combine::sum;
  if (PyUnicode_CompareWithASCIIString(obj, "max") == 0) return Combine::max;
  if (PyUnicode_CompareWithASCIIString(obj, "overwrite") == 0) return Combine::overwrite;
  throw py::value_error("combine: expected 'sum', 'max' or 'overwrite', got " + std::string(py::repr(obj)));
}

/// pv.render: see its docstring below. coverage selects mode="coverage"; values (or
/// None) the per-box values of binary mode.
py::object render_impl(py::handle boxes, py::handle classes, const GridD& grid, std::int64_t num_classes_,
                       py::object dtype, py::object out, bool coverage = false, Combine combine_ = Combine::unset,
                       py::handle values = py::handle(), const EgoPose<double>* pose = nullptr) {
  const int num_classes = checked_num_classes(num_classes_);
  ArrayD b = convert_boxes(boxes);
  const std::size_t n = static_cast<std::size_t>(b.shape(0));
  py::array ids = convert_ids(classes, n, "classes");
  const bool with_values = values && !values.is_none();
  if (with_values && coverage) throw py::value_error("values: not supported with mode='coverage'");
  if (coverage && combine_ == Combine::overwrite)
    throw py::value_error("combine: 'overwrite' needs per-box values (mode='coverage' takes 'sum' or 'max')");
  if (with_values && combine_ == Combine::sum)
    throw py::value_error("combine: per-box values take 'max' (the default) or 'overwrite', not 'sum'");
  const CoverageCombine combine = combine_ == Combine::max ? CoverageCombine::max : CoverageCombine::sum;
  py::object vals;  // a default ArrayD would allocate an empty array on every call
  const double* vals_data = nullptr;
  if (with_values) {
    ArrayD v = as_float64(values, "values");
    if (v.ndim() != 1 || static_cast<std::size_t>(v.size()) != n)
      throw py::value_error("values: expected shape (" + std::to_string(n) + ",), one per box");
    vals_data = v.data();
    vals = std::move(v);
  }
  const ValueCombine value_combine = combine_ == Combine::overwrite ? ValueCombine::overwrite : ValueCombine::max;
  OutType type;
  const OutType fallback = coverage ? OutType::f32 : OutType::u8;
  if (out.is_none()) check_output_size(1, num_classes, grid, dtype.is_none() ? fallback : dtype_arg(dtype));
  if (coverage && out.is_none() && !dtype.is_none() && dtype_arg(dtype) == OutType::boolean)
    throw py::type_error("dtype: bool is not supported by mode='coverage' (use float32, float64 or uint8)");
  py::array result = prepare_out(out, dtype, {num_classes, grid.height, grid.width}, type, fallback);
  if (coverage && type == OutType::boolean)
    throw py::type_error("out: dtype bool is not supported by mode='coverage' (use float32, float64 or uint8)");
  void* data = result.mutable_data();
  with_types(type, ids, data, [&](auto* cls, auto* dst) {
    // render_boxes and render_coverage check the values (NaN, sizes, ids) before they write anything.
    py::gil_scoped_release release;
    auto draw = [&](const double* boxes_n5, const GridD& g) {
      if (with_values) {
        render_box_values(boxes_n5, cls, vals_data, n, g, num_classes, dst, value_combine);
      } else if (!coverage) {
        render_boxes(boxes_n5, cls, n, g, num_classes, dst);
      } else if constexpr (!std::is_same<std::remove_pointer_t<decltype(dst)>, bool>::value) {
        render_coverage(boxes_n5, cls, n, g, num_classes, dst, combine);
      }
    };
    if (!pose) return draw(b.data(), grid);
    // World-frame boxes: checked as given (so that messages name the rows as given), then moved
    // into the grid's frame in one motion and drawn with heading 0.
    check_render_args(b.data(), cls, n, grid, num_classes);
    std::vector<double> moved(5 * n);
    world_boxes_to_grid(b.data(), n, *pose, grid, moved.data());
    GridD drawn = grid;
    drawn.ego_heading = 0.0;
    draw(moved.data(), drawn);
  });
  return std::move(result);
}

/// pv.render_batch: see its docstring below. coverage selects mode="coverage".
py::object render_batch_impl(py::handle boxes, py::handle classes, py::handle frame_index, std::int64_t batch_size,
                             const GridD& grid, std::int64_t num_classes_, py::object dtype, py::object out,
                             std::int64_t threads, bool coverage = false, Combine combine_ = Combine::unset) {
  const int num_classes = checked_num_classes(num_classes_);
  if (batch_size < 1) throw py::value_error("batch_size: must be >= 1");
  if (threads < 0 || threads > 4096) throw py::value_error("threads: must be in [0, 4096] (0 means all cores)");
  ArrayD b = convert_boxes(boxes);
  const std::size_t n = static_cast<std::size_t>(b.shape(0));
  py::array ids = convert_ids(classes, n, "classes");
  auto frames = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(
      convert_ids(frame_index, n, "frame_index"));
  // As in render: binary boxes are OR-ed whatever combine says; coverage takes 'sum' or 'max'.
  if (coverage && combine_ == Combine::overwrite)
    throw py::value_error("combine: 'overwrite' needs per-box values (mode='coverage' takes 'sum' or 'max')");
  const CoverageCombine combine = combine_ == Combine::max ? CoverageCombine::max : CoverageCombine::sum;
  OutType type;
  const OutType fallback = coverage ? OutType::f32 : OutType::u8;
  if (out.is_none()) check_output_size(batch_size, num_classes, grid, dtype.is_none() ? fallback : dtype_arg(dtype));
  if (coverage && out.is_none() && !dtype.is_none() && dtype_arg(dtype) == OutType::boolean)
    throw py::type_error("dtype: bool is not supported by mode='coverage' (use float32, float64 or uint8)");
  py::array result = prepare_out(out, dtype, {batch_size, num_classes, grid.height, grid.width}, type, fallback);
  if (coverage && type == OutType::boolean)
    throw py::type_error("out: dtype bool is not supported by mode='coverage' (use float32, float64 or uint8)");
  void* data = result.mutable_data();
  with_types(type, ids, data, [&](auto* cls, auto* dst) {
    py::gil_scoped_release release;
    if (!coverage) {
      render_batch(b.data(), cls, frames.data(), n, batch_size, grid, num_classes, dst, static_cast<int>(threads));
    } else if constexpr (!std::is_same<std::remove_pointer_t<decltype(dst)>, bool>::value) {
      render_coverage_batch(b.data(), cls, frames.data(), n, batch_size, grid, num_classes, dst, combine,
                            static_cast<int>(threads));
    }
  });
  return std::move(result);
}

// --- the fast calling convention (fastcall.hpp) ----------------------------------

PyObject* render_fastcall(PyObject*, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"boxes", "classes", "grid",    "num_classes", "dtype",
                                        "out",   "mode",    "combine", "values",      "ego_pose"};
    PyObject* a[10];
    parse_arguments("render", names, 4, 10, args, nargs, kwnames, a);
    // Absent options cost nothing: the binary path stays as fast as before.
    const bool coverage = a[6] && choice_arg(a[6], "mode", "binary", "coverage") == 1;
    EgoPose<double> pose;
    const bool posed = ego_pose_arg(a[9], pose);
    return render_impl(a[0], a[1], grid_arg(a[2]), int_arg(a[3], "num_classes"), optional_arg(a[4]), optional_arg(a[5]),
                       coverage, combine_arg(a[7]), a[8] ? py::handle(a[8]) : py::handle(), posed ? &pose : nullptr);
  });
}

PyObject* render_batch_fastcall(PyObject*, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"boxes", "classes", "frame_index", "batch_size", "grid",   "num_classes",
                                        "dtype", "out",     "threads",     "mode",       "combine"};
    PyObject* a[11];
    parse_arguments("render_batch", names, 6, 11, args, nargs, kwnames, a);
    const bool coverage = a[9] && choice_arg(a[9], "mode", "binary", "coverage") == 1;
    return render_batch_impl(a[0], a[1], a[2], int_arg(a[3], "batch_size"), grid_arg(a[4]),
                             int_arg(a[5], "num_classes"), optional_arg(a[6]), optional_arg(a[7]),
                             a[8] ? int_arg(a[8], "threads") : 0, coverage, combine_arg(a[10]));
  });
}

PyMethodDef fast_methods[] = {
    {"render", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&render_fastcall)),
     METH_FASTCALL | METH_KEYWORDS,
     "render(boxes, classes, grid, num_classes, dtype=None, out=None, mode='binary', combine=None, values=None,"
     " ego_pose=None)"
     "\n--\n\n"
     "Render plan-view boxes into a (num_classes, H, W) array, one channel per class.\n\n"
     "boxes: (N, 5) of (x, y, yaw, length, width) in metres and radians, finite, length and width > 0.\n"
     "classes: (N,) integer class ids in [0, num_classes) (int32 and int64 cross without a copy).\n"
     "grid: a PlanGrid. dtype: uint8 (the default in binary mode), bool, float32 (the default in\n"
     "coverage mode) or float64.\n"
     "out: optional C-contiguous writable array of shape (num_classes, H, W) and a supported dtype to\n"
     "render into (a torch tensor's .numpy() view works: zero copy); it is returned.\n\n"
     "mode='binary': a pixel is 1 when its centre lies inside a box of that class (edges: top-left\n"
     "rule); boxes of a class are OR-ed (every combine gives the OR).\n"
     "mode='coverage': a pixel holds the exact fraction of its area covered, in [0, 1] (float32,\n"
     "float64; uint8 holds round(255 * coverage); bool is rejected). The boxes of a class combine by\n"
     "combine='sum' (the default), min(1, sum of coverages), exact for boxes that do not overlap, or 'max'.\n"
     "values: optional (N,) per-box values (binary mode): box i writes values[i] instead of 1 on the\n"
     "same pixels, composited by combine='max' (the default; the background is 0, so values <= 0 never\n"
     "show) or 'overwrite' (the last box in input order wins). Values must fit the output dtype:\n"
     "integers in [0, 255] for uint8, 0 or 1 for bool, finite for float32 and float64.\n"
     "ego_pose: None (boxes in the ego frame), or (x, y, psi), the ego's pose in the world frame of\n"
     "the boxes: they are taken to the ego frame in C++ (as world_to_ego: centre R(-psi) (c - (x, y)),\n"
     "yaw - psi) and turned by grid.ego_heading, in one rigid motion, in every mode.\n\n"
     "render zeroes the output (out included) before drawing. The GIL is released while rendering.\n"
     "Bad input raises ValueError or TypeError naming the argument before anything is written."},
    {"render_batch", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&render_batch_fastcall)),
     METH_FASTCALL | METH_KEYWORDS,
     "render_batch(boxes, classes, frame_index, batch_size, grid, num_classes, dtype=None, out=None, threads=0,"
     " mode='binary', combine=None)"
     "\n--\n\n"
     "Render a batch of frames into a (batch_size, num_classes, H, W) array.\n\n"
     "boxes (N, 5) and classes (N,) as in render; frame_index (N,) integers in [0, batch_size) say which\n"
     "frame each box belongs to. Frame f equals render() of the boxes with frame_index == f (same mode\n"
     "and combine). threads: worker threads (0 = all cores), started per call with the GIL released.\n"
     "dtype, out, mode ('binary' or 'coverage') and combine ('sum' or 'max' in coverage mode) as in\n"
     "render; bad input raises ValueError or TypeError naming the argument before any write.\n"
     "render_batch zeroes the output (out included) before drawing."},
    {nullptr, nullptr, 0, nullptr}};

}  // namespace

void bind_raster(py::module_& m) {
  // PLANVIEW_ISA may only lower the backend; a typo should not pass unnoticed.
  if (const char* env = std::getenv("PLANVIEW_ISA")) {
    const SimdBackend wanted = parse_simd_backend(env);  // ValueError for an unknown name
    if (!simd_backend_supported(wanted))
      throw py::import_error(std::string("PLANVIEW_ISA=") + env +
                             " is not supported on this CPU (best: " + simd_backend_name(best_simd_backend()) + ")");
  }
  add_fast_methods(m, fast_methods);

  m.def(
      "simd_backend", [] { return std::string(simd_backend_name(simd_backend())); },
      "The SIMD kernel in use: 'scalar', 'sse2', 'avx2', 'avx512' or 'neon'. By default the best this\n"
      "CPU supports, unless PLANVIEW_ISA (read at import) or set_simd_backend chose another. All give\n"
      "identical images.");
  m.def(
      "simd_backends",
      [] {
        py::list names;
        for (SimdBackend b : supported_simd_backends()) names.append(simd_backend_name(b));
        return names;
      },
      "The SIMD kernels this CPU supports, lowest first.");
  m.def(
      "set_simd_backend",
      [](const std::string& name) {
        return std::string(simd_backend_name(set_simd_backend(parse_simd_backend(name))));
      },
      py::arg("name"),
      "Use the named SIMD kernel from now on (all threads) and return the previous one's name; for tests\n"
      "and benchmarks. Raises ValueError for an unknown or unsupported name.");
}

}  // namespace planview::bindings
