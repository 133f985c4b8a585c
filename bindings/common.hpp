// Shared helpers of the binding files: argument conversion and validation.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace planview::bindings {

namespace py = pybind11;

void bind_geometry(py::module_& m);
void bind_raster(py::module_& m);
void bind_metrics(py::module_& m);
void bind_front_depth(py::module_& m);
void bind_layers(py::module_& m);
void bind_diff(py::module_& m);

/// Whether h is a C-contiguous numpy array of T's own dtype number in native byte
/// order, usable without conversion. Read off the array's descriptor: isinstance on
/// py::array_t<T> builds a dtype and asks numpy whether it casts (tens of ns, paid by
/// every argument of every per-sample call). An equivalent dtype of another number
/// (int64 as 'q'), a list or a strided view is not matched and takes the converting path.
template <typename T>
inline bool is_native_array(py::handle h) {
  if (!py::detail::npy_api::get().PyArray_Check_(h.ptr())) return false;
  const auto* arr = py::detail::array_proxy(h.ptr());
  const auto* descr = py::detail::array_descriptor_proxy(arr->descr);
  return descr->type_num == py::detail::npy_format_descriptor<T>::value &&
         (descr->byteorder == '=' || descr->byteorder == '|') &&
         (arr->flags & py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_) != 0;
}

/// `obj` as a C-contiguous float64 array, or TypeError naming `name` when it is not numeric.
inline py::array_t<double, py::array::c_style> as_float64(const py::handle& obj, const char* name) {
  py::array arr = py::array::ensure(obj);
  if (!arr) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + ": expected a numeric array");
  }
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(std::string(name) + ": expected a float or integer array, got dtype " +
                         std::string(py::str(arr.dtype())));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
}

/// Wraps py::vectorize(f): broadcasting failures become ValueError naming the
/// arguments (pybind11 raises RuntimeError), errors raised by f pass through.
template <typename F>
auto vectorized(F f, const char* names) {
  return [vf = py::vectorize(f), names](auto... args) mutable -> py::object {
    using Arr = py::array_t<double, py::array::forcecast>;
    auto as_array = [names](const py::object& o) {
      if (o.is_none()) throw py::type_error(std::string(names) + ": expected numbers, got None");
      Arr a = Arr::ensure(o);
      if (!a) {
        PyErr_Clear();
        throw py::type_error(std::string(names) + ": expected numbers or numeric arrays");
      }
      return a;
    };
    try {
      return vf(as_array(args)...);
    } catch (const py::builtin_exception&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw py::value_error(std::string(names) + ": " + e.what());
    }
  };
}

/// Raises ValueError naming `name` unless every element of a float64 array is finite.
inline void require_finite(const py::array_t<double, py::array::c_style>& arr, const char* name) {
  const double* p = arr.data();
  for (py::ssize_t i = 0; i < arr.size(); ++i)
    if (!std::isfinite(p[i])) throw py::value_error(std::string(name) + ": contains NaN or infinity");
}

}  // namespace planview::bindings
