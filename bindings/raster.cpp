// Bindings of raster/: pv.render.
#include <cstdint>
#include <cstring>
#include <vector>

#include "common.hpp"
#include "planview/grid.hpp"
#include "planview/raster/render.hpp"

namespace planview::bindings {

namespace {

using GridD = PlanGrid<double>;

enum class OutType { u8, boolean, f32, f64 };

OutType out_type_of(const py::dtype& dt, const char* name) {
  const char kind = dt.kind();
  const auto size = dt.itemsize();
  if (kind == 'u' && size == 1) return OutType::u8;
  if (kind == 'b') return OutType::boolean;
  if (kind == 'f' && size == 4) return OutType::f32;
  if (kind == 'f' && size == 8) return OutType::f64;
  throw py::type_error(std::string(name) + ": unsupported dtype " + std::string(py::str(dt)) +
                       " (use uint8, bool, float32 or float64)");
}

py::dtype dtype_of(OutType t) {
  switch (t) {
    case OutType::u8: return py::dtype::of<std::uint8_t>();
    case OutType::boolean: return py::dtype::of<bool>();
    case OutType::f32: return py::dtype::of<float>();
    default: return py::dtype::of<double>();
  }
}

/// Boxes and class ids, converted and checked for shape and dtype (values are
/// checked by check_render_args, in C++, before anything is written).
struct BoxInput {
  py::array_t<double, py::array::c_style> boxes;
  std::vector<std::int32_t> classes;
  std::size_t n = 0;
};

BoxInput convert_boxes(const py::handle& boxes, const py::handle& classes, int num_classes) {
  BoxInput in;
  in.boxes = as_float64(boxes, "boxes");
  if (in.boxes.ndim() == 1 && in.boxes.size() == 0)
    in.boxes = py::array_t<double, py::array::c_style>(std::vector<py::ssize_t>{0, 5});
  if (in.boxes.ndim() != 2 || in.boxes.shape(1) != 5)
    throw py::value_error("boxes: expected shape (N, 5) of (x, y, yaw, length, width), got ndim " +
                          std::to_string(in.boxes.ndim()));
  in.n = static_cast<std::size_t>(in.boxes.shape(0));

  py::array cls = py::array::ensure(classes);
  if (!cls) {
    PyErr_Clear();
    throw py::type_error("classes: expected an integer array");
  }
  const char kind = cls.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    if (!(cls.size() == 0 && kind == 'f'))  // an empty list arrives as float64
      throw py::type_error("classes: expected integer class ids, got dtype " + std::string(py::str(cls.dtype())));
  }
  if (cls.ndim() > 1 || static_cast<std::size_t>(cls.size()) != in.n)
    throw py::value_error("classes: expected shape (" + std::to_string(in.n) + ",), one id per box");
  auto ids = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(cls);
  if (kind == 'u' && cls.dtype().itemsize() == 8) {
    // uint64 ids above int64's range wrap when cast; compare as unsigned.
    auto u = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(cls);
    for (py::ssize_t i = 0; i < u.size(); ++i)
      if (u.data()[i] >= static_cast<std::uint64_t>(num_classes))
        throw py::value_error("classes: id at " + std::to_string(i) + " is outside [0, num_classes)");
  }
  in.classes.resize(in.n);
  for (std::size_t i = 0; i < in.n; ++i) {
    const std::int64_t c = ids.data()[i];
    if (c < 0 || c >= num_classes)
      throw py::value_error("classes: id " + std::to_string(c) + " at " + std::to_string(i) +
                            " is outside [0, num_classes=" + std::to_string(num_classes) + ")");
    in.classes[i] = static_cast<std::int32_t>(c);
  }
  return in;
}

/// The output array: the caller's `out` after checks, or a new one.
py::array prepare_out(const py::object& out, const py::object& dtype, const std::vector<py::ssize_t>& shape,
                      OutType& type) {
  if (out.is_none()) {
    type = dtype.is_none() ? OutType::u8 : out_type_of(py::dtype::from_args(dtype), "dtype");
    return py::array(dtype_of(type), shape);
  }
  if (!py::isinstance<py::array>(out))
    throw py::type_error("out: expected a numpy array (use tensor.numpy() for a torch tensor)");
  py::array arr = py::reinterpret_borrow<py::array>(out);
  type = out_type_of(arr.dtype(), "out");
  if (!dtype.is_none() && out_type_of(py::dtype::from_args(dtype), "dtype") != type)
    throw py::type_error("out: dtype " + std::string(py::str(arr.dtype())) + " differs from the dtype argument");
  std::string want = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) want += std::to_string(shape[i]) + (i + 1 < shape.size() ? ", " : ")");
  bool same = static_cast<std::size_t>(arr.ndim()) == shape.size();
  for (std::size_t i = 0; same && i < shape.size(); ++i) same = arr.shape(i) == shape[i];
  if (!same) throw py::value_error("out: expected shape " + want);
  if (!(arr.flags() & py::array::c_style)) throw py::value_error("out: must be C-contiguous");
  if (!arr.writeable()) throw py::value_error("out: is read-only");
  return arr;
}

template <typename Out>
void render_typed(const BoxInput& in, const GridD& grid, int num_classes, void* out) {
  render_boxes(in.boxes.data(), in.classes.data(), in.n, grid, num_classes, static_cast<Out*>(out));
}

}  // namespace

void bind_raster(py::module_& m) {
  m.def(
      "render",
      [](py::object boxes, py::object classes, const GridD& grid, int num_classes, py::object dtype,
         py::object out) {
        if (num_classes < 1) throw py::value_error("num_classes: must be >= 1");
        BoxInput in = convert_boxes(boxes, classes, num_classes);
        OutType type;
        py::array result = prepare_out(out, dtype, {num_classes, grid.height, grid.width}, type);
        void* data = result.mutable_data();
        {
          // render_boxes checks the values (NaN, sizes) before it writes anything.
          py::gil_scoped_release release;
          switch (type) {
            case OutType::u8: render_typed<std::uint8_t>(in, grid, num_classes, data); break;
            case OutType::boolean: render_typed<bool>(in, grid, num_classes, data); break;
            case OutType::f32: render_typed<float>(in, grid, num_classes, data); break;
            case OutType::f64: render_typed<double>(in, grid, num_classes, data); break;
          }
        }
        return result;
      },
      py::arg("boxes"), py::arg("classes"), py::arg("grid"), py::arg("num_classes"), py::arg("dtype") = py::none(),
      py::arg("out") = py::none(),
      "Render plan-view boxes into a (num_classes, H, W) array, one binary channel per class.\n\n"
      "boxes: (N, 5) of (x, y, yaw, length, width) in metres and radians, finite, length and width > 0.\n"
      "classes: (N,) integer class ids in [0, num_classes).\n"
      "grid: a PlanGrid. dtype: uint8 (default), bool, float32 or float64.\n"
      "out: optional C-contiguous writable array of shape (num_classes, H, W) and a supported dtype to\n"
      "render into (a torch tensor's .numpy() view works: zero copy); it is returned.\n\n"
      "A pixel is 1 when its centre lies inside a box of that class (edges: top-left rule). The GIL is\n"
      "released while rendering. Bad input raises ValueError or TypeError naming the argument before\n"
      "anything is written.");
}

}  // namespace planview::bindings
