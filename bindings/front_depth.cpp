// Bindings of raster/front_depth.hpp: pv.render_front_depth.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "planview/raster/front_depth.hpp"

namespace planview::bindings {

namespace {

using ArrayD = py::array_t<double, py::array::c_style>;

/// An (N, 4) float64 array of (u0, v0, u1, v1); an empty sequence counts as zero boxes.
ArrayD as_boxes2d(const py::handle& obj) {
  if (obj.is_none()) throw py::type_error("boxes2d: expected an (N, 4) array, got None");
  ArrayD arr = as_float64(obj, "boxes2d");
  if (arr.ndim() == 1 && arr.size() == 0) return ArrayD(std::vector<py::ssize_t>{0, 4});
  if (arr.ndim() != 2 || arr.shape(1) != 4) throw py::value_error("boxes2d: expected shape (N, 4) of (u0, v0, u1, v1)");
  return arr;
}

std::pair<std::int64_t, std::int64_t> size_arg(const py::object& size) {
  if (size.is_none() || !py::isinstance<py::sequence>(size) || py::isinstance<py::str>(size) || py::len(size) != 2)
    throw py::type_error("size: expected a pair (H, W) of integers");
  py::sequence s = py::reinterpret_borrow<py::sequence>(size);
  std::int64_t hw[2];
  for (int k = 0; k < 2; ++k) {
    py::object v = s[static_cast<std::size_t>(k)];
    if (PyBool_Check(v.ptr()) || !PyIndex_Check(v.ptr()))
      throw py::type_error("size: expected a pair (H, W) of integers");
    int overflow = 0;
    py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
    if (!index) throw py::error_already_set();
    hw[k] = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    if (overflow) throw py::value_error("size: out of range");
  }
  if (hw[0] < 1 || hw[1] < 1) throw py::value_error("size: height and width must be >= 1");
  if (hw[0] > max_pixels_per_channel / hw[1])
    throw py::value_error("size: more than max_pixels_per_channel (2^31 - 1) pixels");
  return {hw[0], hw[1]};
}

py::array_t<float> render_front_depth_py(const py::object& boxes2d, const py::object& depths_, const py::object& size,
                                         const py::object& background_, const py::object& out) {
  ArrayD boxes = as_boxes2d(boxes2d);
  const std::size_t n = static_cast<std::size_t>(boxes.shape(0));
  if (depths_.is_none()) throw py::type_error("depths: expected an (N,) array, got None");
  ArrayD depths = as_float64(depths_, "depths");
  if (depths.ndim() > 1 || static_cast<std::size_t>(depths.size()) != n)
    throw py::value_error("depths: expected shape (" + std::to_string(n) + ",), one per box");
  const auto [h, w] = size_arg(size);
  // Any real number (Python or numpy scalar, 0-d array); not None, bool or str.
  if (background_.is_none() || PyBool_Check(background_.ptr()) || PyUnicode_Check(background_.ptr()) ||
      PyBytes_Check(background_.ptr()))
    throw py::type_error("background: expected a number");
  PyObject* as_float = PyNumber_Float(background_.ptr());
  if (!as_float) {
    PyErr_Clear();
    throw py::type_error("background: expected a number");
  }
  const double background = PyFloat_AsDouble(as_float);
  Py_DECREF(as_float);
  py::array_t<float> result;
  if (out.is_none()) {
    result = py::array_t<float>(std::vector<py::ssize_t>{h, w});
  } else {
    if (!py::isinstance<py::array>(out))
      throw py::type_error("out: expected a numpy array (use tensor.numpy() for a torch tensor)");
    py::array arr = py::reinterpret_borrow<py::array>(out);
    const py::dtype dt = arr.dtype();
    if (dt.kind() != 'f' || dt.itemsize() != 4 || !py::isinstance<py::array_t<float>>(arr))
      throw py::type_error("out: expected dtype float32 in native byte order, got " + std::string(py::str(dt)));
    if (arr.ndim() != 2 || arr.shape(0) != h || arr.shape(1) != w)
      throw py::value_error("out: expected shape (" + std::to_string(h) + ", " + std::to_string(w) + ")");
    if (!(arr.flags() & py::array::c_style)) throw py::value_error("out: must be C-contiguous");
    if (!arr.writeable()) throw py::value_error("out: is read-only");
    result = py::reinterpret_borrow<py::array_t<float>>(arr);
  }
  check_front_depth_args(boxes.data(), depths.data(), n, h, w, background);  // ValueError before any write
  float* dst = result.mutable_data();
  {
    py::gil_scoped_release release;
    render_front_depth(boxes.data(), depths.data(), n, h, w, background, dst);
  }
  return result;
}

}  // namespace

void bind_front_depth(py::module_& m) {
  m.def("render_front_depth", &render_front_depth_py, py::arg("boxes2d"), py::arg("depths"), py::arg("size"),
        py::arg("background") = py::float_(0.0), py::arg("out") = py::none(),
        "The front-view object depth map (the paper's FVD baseline) as an (H, W) float32 array.\n\n"
        "boxes2d: (N, 4) image boxes (u0, v0, u1, v1) in pixels, u the column and v the row, no NaN\n"
        "(infinities are clipped). depths: (N,) finite depths > 0. size: (H, W).\n"
        "background: the value of pixels no box covers. out: optional C-contiguous writable float32\n"
        "array of shape (H, W) to render into; it is returned.\n\n"
        "Box i covers the pixels whose centre (c + 0.5, r + 0.5) lies in [u0, u1) x [v0, v1), clipped to\n"
        "the image; a box with u1 <= u0 or v1 <= v0 covers nothing. Where boxes overlap the smallest\n"
        "depth wins. The GIL is released while rendering. Bad input raises ValueError or TypeError\n"
        "naming the argument before anything is written.");
}

}  // namespace planview::bindings
