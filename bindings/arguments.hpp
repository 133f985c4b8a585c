// Argument and output-buffer helpers shared by the rendering bindings (raster.cpp,
// layers.cpp): output dtypes, the `out` checks, memory limits, grid and integer
// arguments. Each raises ValueError or TypeError naming the argument.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "common.hpp"
#include "planview/grid.hpp"
#include "planview/views.hpp"

namespace planview::bindings {

/// The output element types the renderers write.
enum class OutType { u8, boolean, f32, f64 };

inline OutType out_type_of(const py::dtype& dt, const char* name) {
  const char kind = dt.kind();
  const char order = dt.byteorder();  // '=' native, '|' not applicable, '<' or '>' explicit
  const std::uint16_t probe = 1;
  const char native = *reinterpret_cast<const unsigned char*>(&probe) == 1 ? '<' : '>';
  if (order != '=' && order != '|' && order != native)
    throw py::type_error(std::string(name) + ": dtype " + std::string(py::str(dt)) + " is not in native byte order");
  const auto size = dt.itemsize();
  if (kind == 'u' && size == 1) return OutType::u8;
  if (kind == 'b') return OutType::boolean;
  if (kind == 'f' && size == 4) return OutType::f32;
  if (kind == 'f' && size == 8) return OutType::f64;
  throw py::type_error(std::string(name) + ": unsupported dtype " + std::string(py::str(dt)) +
                       " (use uint8, bool, float32 or float64)");
}

inline py::dtype dtype_of(OutType t) {
  switch (t) {
    case OutType::u8:
      return py::dtype::of<std::uint8_t>();
    case OutType::boolean:
      return py::dtype::of<bool>();
    case OutType::f32:
      return py::dtype::of<float>();
    default:
      return py::dtype::of<double>();
  }
}

inline std::string shape_text(const std::vector<py::ssize_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += std::to_string(shape[i]) + (i + 1 < shape.size() ? ", " : "");
  return s + ")";
}

/// The dtype argument as an output type; TypeError naming `dtype` for anything else.
inline OutType dtype_arg(const py::object& dtype) {
  py::dtype dt;
  try {
    dt = py::dtype::from_args(dtype);
  } catch (py::error_already_set&) {
    throw py::type_error("dtype: " + std::string(py::repr(dtype)) +
                         " is not a dtype (use uint8, bool, float32 or float64)");
  }
  return out_type_of(dt, "dtype");
}

/// The output array: the caller's `out` after checks, or a new one (of `fallback`
/// when no dtype is given).
inline py::array prepare_out(const py::object& out, const py::object& dtype, std::initializer_list<py::ssize_t> shape,
                             OutType& type, OutType fallback = OutType::u8) {
  if (out.is_none()) {
    type = dtype.is_none() ? fallback : dtype_arg(dtype);
    return py::array(dtype_of(type), std::vector<py::ssize_t>(shape));
  }
  if (!py::isinstance<py::array>(out))
    throw py::type_error("out: expected a numpy array (use tensor.numpy() for a torch tensor)");
  py::array arr = py::reinterpret_borrow<py::array>(out);
  type = out_type_of(arr.dtype(), "out");
  if (!dtype.is_none() && dtype_arg(dtype) != type)
    throw py::type_error("out: dtype " + std::string(py::str(arr.dtype())) + " differs from the dtype argument");
  bool same = static_cast<std::size_t>(arr.ndim()) == shape.size();
  py::ssize_t axis = 0;
  for (auto it = shape.begin(); same && it != shape.end(); ++it) same = arr.shape(axis++) == *it;
  if (!same) throw py::value_error("out: expected shape " + shape_text(std::vector<py::ssize_t>(shape)));
  if (!(arr.flags() & py::array::c_style)) throw py::value_error("out: must be C-contiguous");
  if (!arr.writeable()) throw py::value_error("out: is read-only");
  return arr;
}

inline int checked_num_classes(std::int64_t num_classes) {
  if (num_classes < 1) throw py::value_error("num_classes: must be >= 1");
  if (num_classes > (1 << 20)) throw py::value_error("num_classes: more than 2^20 channels");
  return static_cast<int>(num_classes);
}

/// This machine's physical memory in bytes (2^46 where unknown).
inline std::int64_t physical_memory_bytes() {
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGESIZE)
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) return std::int64_t(pages) * std::int64_t(page);
#endif
  return std::int64_t(1) << 46;
}

/// Refuses a new output larger than physical memory before numpy tries to allocate it.
inline void check_output_size(std::int64_t frames, int num_classes, const PlanGrid<double>& grid, OutType type) {
  const std::int64_t elem = type == OutType::f64 ? 8 : type == OutType::f32 ? 4 : 1;
  const std::int64_t limit = physical_memory_bytes();
  if (grid.num_pixels() > limit / elem / num_classes / frames)
    throw py::value_error("num_classes, grid: the output (" + std::to_string(frames) + " x " +
                          std::to_string(num_classes) + " x " + std::to_string(grid.height) + " x " +
                          std::to_string(grid.width) + ") would not fit in this machine's memory");
}

/// The grid argument: a PlanGrid, or TypeError.
inline const PlanGrid<double>& grid_arg(py::handle h) {
  // PlanGrid's pybind11 type record, looked up once: isinstance and cast would each
  // hash its type name again on every call.
  static const py::detail::type_info* const grid_type = py::detail::get_type_info(typeid(PlanGrid<double>), true);
  py::detail::type_caster_generic caster(grid_type);
  if (!caster.load(h, false) || !caster.value) throw py::type_error("grid: expected a planview.PlanGrid");
  return *static_cast<const PlanGrid<double>*>(caster.value);
}

/// An integer argument (int or anything with __index__, not bool, not None).
inline std::int64_t int_arg(py::handle h, const char* name) {
  PyObject* obj = h.ptr();
  if (obj == Py_None || (!PyLong_Check(obj) && !PyIndex_Check(obj)))
    throw py::type_error(std::string(name) + ": expected an integer");
  if (PyBool_Check(obj)) throw py::type_error(std::string(name) + ": expected an integer, not a bool");
  int overflow = 0;
  py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(obj));
  if (!index) throw py::error_already_set();
  const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow) throw py::value_error(std::string(name) + ": out of range");
  return v;
}

/// A real number (Python or numpy scalar, 0-d array), not None, bool or str.
inline double real_arg(py::handle obj, const char* name) {
  if (obj.is_none() || PyBool_Check(obj.ptr()) || PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr()))
    throw py::type_error(std::string(name) + ": expected a number");
  if (PyFloat_Check(obj.ptr())) return PyFloat_AS_DOUBLE(obj.ptr());
  PyObject* f = PyNumber_Float(obj.ptr());
  if (!f) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + ": expected a number");
  }
  const double v = PyFloat_AsDouble(f);
  Py_DECREF(f);
  return v;
}

/// The ego_pose argument: absent or None (false), or the pose (x, y, psi) as a tuple,
/// list or array of three real numbers, all finite (true, with `pose` set).
inline bool ego_pose_arg(py::handle obj, EgoPose<double>& pose) {
  if (!obj || obj.is_none()) return false;
  double v[3];
  if (PyTuple_Check(obj.ptr()) && PyTuple_GET_SIZE(obj.ptr()) == 3) {  // the common case: no numpy array
    for (Py_ssize_t i = 0; i < 3; ++i) v[i] = real_arg(PyTuple_GET_ITEM(obj.ptr(), i), "ego_pose");
  } else {
    if (PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr()))
      throw py::type_error("ego_pose: expected (x, y, psi), three numbers");
    const py::array_t<double, py::array::c_style> a = as_float64(obj, "ego_pose");
    if (a.ndim() != 1 || a.size() != 3) throw py::value_error("ego_pose: expected (x, y, psi), shape (3,)");
    for (int i = 0; i < 3; ++i) v[i] = a.data()[i];
  }
  if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw py::value_error("ego_pose: is not finite");
  pose = EgoPose<double>{v[0], v[1], v[2]};
  return true;
}

}  // namespace planview::bindings
