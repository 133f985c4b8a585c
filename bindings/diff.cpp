// Differentiable rendering: the soft forward and the gradient with respect to the
// boxes (planview/raster/coverage_grad.hpp), for planview.torch.render.
#include <cstdint>
#include <string>
#include <vector>

#include "arguments.hpp"
#include "common.hpp"
#include "planview/raster/coverage_grad.hpp"

namespace planview::bindings {

namespace {

using ArrayD = py::array_t<double, py::array::c_style>;
using ArrayI = py::array_t<std::int64_t, py::array::c_style>;

ArrayD diff_boxes(const py::handle& boxes) {
  ArrayD arr = as_float64(boxes, "boxes");
  if (arr.ndim() == 1 && arr.size() == 0) return ArrayD(std::vector<py::ssize_t>{0, 5});
  if (arr.ndim() != 2 || arr.shape(1) != 5)
    throw py::value_error("boxes: expected shape (N, 5) of (x, y, yaw, length, width)");
  return arr;
}

ArrayI diff_classes(const py::handle& classes, py::ssize_t n) {
  py::array arr = py::array::ensure(classes);
  if (!arr) {
    PyErr_Clear();
    throw py::type_error("classes: expected an integer array");
  }
  const char kind = arr.dtype().kind();
  if (kind != 'i' && kind != 'u') throw py::type_error("classes: expected an integer array");
  ArrayI ids = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
  if (ids.ndim() != 1 || ids.size() != n)
    throw py::value_error("classes: expected shape (" + std::to_string(n) + ",), one per box");
  return ids;
}

py::array render_soft_impl(py::handle boxes, py::handle classes, const PlanGrid<double>& grid,
                           std::int64_t num_classes_, double softness, py::object dtype) {
  const int num_classes = checked_num_classes(num_classes_);
  ArrayD b = diff_boxes(boxes);
  const py::ssize_t n = b.shape(0);
  ArrayI ids = diff_classes(classes, n);
  const OutType type = dtype.is_none() ? OutType::f32 : dtype_arg(dtype);
  if (type != OutType::f32 && type != OutType::f64) throw py::type_error("dtype: expected float32 or float64");
  check_output_size(1, num_classes, grid, type);
  py::array result(dtype_of(type), std::vector<py::ssize_t>{num_classes, grid.height, grid.width});
  void* data = result.mutable_data();
  {
    py::gil_scoped_release release;
    if (type == OutType::f32)
      render_soft(b.data(), ids.data(), std::size_t(n), grid, num_classes, softness, static_cast<float*>(data));
    else
      render_soft(b.data(), ids.data(), std::size_t(n), grid, num_classes, softness, static_cast<double*>(data));
  }
  return result;
}

ArrayD render_grad_impl(py::handle boxes, py::handle classes, const PlanGrid<double>& grid, std::int64_t num_classes_,
                        py::handle grad_out, double softness) {
  const int num_classes = checked_num_classes(num_classes_);
  ArrayD b = diff_boxes(boxes);
  const py::ssize_t n = b.shape(0);
  ArrayI ids = diff_classes(classes, n);
  // A float32 grad_out (what torch hands a float32 render) is read in place; anything
  // else is converted to float64 once.
  py::array g_any = py::array::ensure(grad_out);
  if (!g_any) PyErr_Clear();
  using ArrayF = py::array_t<float, py::array::c_style>;
  const bool in_place_f32 = g_any && ArrayF::check_(g_any);
  ArrayF g32 = in_place_f32 ? py::reinterpret_borrow<ArrayF>(g_any) : ArrayF();
  ArrayD g64 = in_place_f32 ? ArrayD() : as_float64(grad_out, "grad_out");
  const py::array& g = in_place_f32 ? static_cast<const py::array&>(g32) : static_cast<const py::array&>(g64);
  if (g.ndim() != 3 || g.shape(0) != num_classes || g.shape(1) != grid.height || g.shape(2) != grid.width)
    throw py::value_error("grad_out: expected shape " + shape_text({num_classes, grid.height, grid.width}));
  ArrayD result(std::vector<py::ssize_t>{n, 5});
  double* dst = result.mutable_data();
  {
    py::gil_scoped_release release;
    if (in_place_f32)
      render_grad(b.data(), ids.data(), std::size_t(n), grid, num_classes, g32.data(), softness, dst);
    else
      render_grad(b.data(), ids.data(), std::size_t(n), grid, num_classes, g64.data(), softness, dst);
  }
  return result;
}

}  // namespace

void bind_diff(py::module_& m) {
  m.def(
      "render_soft",
      [](py::handle boxes, py::handle classes, py::handle grid, py::handle num_classes, double softness,
         py::object dtype) {
        return render_soft_impl(boxes, classes, grid_arg(grid), int_arg(num_classes, "num_classes"), softness, dtype);
      },
      py::arg("boxes"), py::arg("classes"), py::arg("grid"), py::arg("num_classes"), py::arg("softness"),
      py::arg("dtype") = py::none(),
      "Soft (sigmoid-edged) render of boxes into a (num_classes, H, W) float32 or float64 array.\n\n"
      "A box's value at a pixel centre is the product of sigmoid(d_k / softness) over its four edges, d_k\n"
      "the signed distance (metres, positive inside) to edge line k; boxes of a class add, saturating at 1.\n"
      "Pixels farther than 16 * softness outside an edge line get nothing (their value is < 1.2e-7).\n"
      "softness must be finite and > 0. The GIL is released.");
  m.def(
      "render_grad",
      [](py::handle boxes, py::handle classes, py::handle grid, py::handle num_classes, py::handle grad_out,
         double softness) {
        return render_grad_impl(boxes, classes, grid_arg(grid), int_arg(num_classes, "num_classes"), grad_out,
                                softness);
      },
      py::arg("boxes"), py::arg("classes"), py::arg("grid"), py::arg("num_classes"), py::arg("grad_out"),
      py::arg("softness") = 0.0,
      "The (N, 5) float64 gradient dL/d(x, y, yaw, length, width) of L = sum(grad_out * image).\n\n"
      "image is render(mode='coverage') for softness 0 (exact boundary integrals along the edges) or\n"
      "render_soft(softness) for softness > 0; grad_out has shape (num_classes, H, W), any real dtype (a\n"
      "C-contiguous float32 array is read in place, others are converted to float64). The gradient is that\n"
      "of the saturated per-class sum min(1, S) of the boxes' values: pixels with S > 1 pass none.\n"
      "The GIL is released.");
}

}  // namespace planview::bindings
