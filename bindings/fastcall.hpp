// CPython's fast calling convention for the per-sample entry points (render,
// render_batch, the map layers): pybind11's keyword handling costs about a microsecond
// per call, as much as drawing a dozen boxes, so these take METH_FASTCALL |
// METH_KEYWORDS and sort their arguments by hand.
#pragma once

#include <new>
#include <stdexcept>
#include <string>

#include "common.hpp"

namespace planview::bindings {

/// Sorts positional and keyword arguments into slots[0, count) by the names;
/// missing optional slots stay null. Raises TypeError as CPython would.
inline void parse_arguments(const char* function, const char* const* names, int required, int count,
                            PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames, PyObject** slots) {
  if (nargs > count)
    throw py::type_error(std::string(function) + "() takes at most " + std::to_string(count) + " arguments (" +
                         std::to_string(nargs) + " given)");
  for (int i = 0; i < count; ++i) slots[i] = i < nargs ? args[i] : nullptr;
  const Py_ssize_t nkw = kwnames ? PyTuple_GET_SIZE(kwnames) : 0;
  for (Py_ssize_t k = 0; k < nkw; ++k) {
    PyObject* key = PyTuple_GET_ITEM(kwnames, k);
    int slot = -1;
    for (int i = 0; i < count && slot < 0; ++i)
      if (PyUnicode_CompareWithASCIIString(key, names[i]) == 0) slot = i;
    if (slot < 0)
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" +
                           py::str(key).cast<std::string>() + "'");
    if (slots[slot])
      throw py::type_error(std::string(function) + "() got multiple values for argument '" + names[slot] + "'");
    slots[slot] = args[nargs + k];
  }
  for (int i = 0; i < required; ++i)
    if (!slots[i]) throw py::type_error(std::string(function) + "() missing required argument '" + names[i] + "'");
}

/// One of the allowed names of a string option: its index, or ValueError/TypeError naming it.
inline int choice_arg(PyObject* obj, const char* name, const char* first, const char* second) {
  if (!PyUnicode_Check(obj)) throw py::type_error(std::string(name) + ": expected '" + first + "' or '" + second + "'");
  if (PyUnicode_CompareWithASCIIString(obj, first) == 0) return 0;
  if (PyUnicode_CompareWithASCIIString(obj, second) == 0) return 1;
  throw py::value_error(std::string(name) + ": expected '" + first + "' or '" + second + "', got " +
                        std::string(py::repr(obj)));
}

inline py::object optional_arg(PyObject* obj) { return obj ? py::reinterpret_borrow<py::object>(obj) : py::none(); }

/// Runs f, turning C++ exceptions into the Python error they stand for.
template <typename F>
PyObject* guarded(F&& f) {
  try {
    return f().release().ptr();
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (py::builtin_exception& e) {
    e.set_error();
  } catch (const std::invalid_argument& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const std::bad_alloc&) {
    PyErr_NoMemory();
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  }
  return nullptr;
}

/// Adds the functions of defs (terminated by a null name) to module m.
inline void add_fast_methods(py::module_& m, PyMethodDef* defs) {
  for (PyMethodDef* def = defs; def->ml_name; ++def) {
    py::object f = py::reinterpret_steal<py::object>(PyCFunction_NewEx(def, nullptr, m.attr("__name__").ptr()));
    if (!f) throw py::error_already_set();
    m.attr(def->ml_name) = f;
  }
}

}  // namespace planview::bindings
