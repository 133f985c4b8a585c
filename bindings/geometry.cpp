// Bindings of angles.hpp, camera.hpp, box.hpp and grid.hpp.
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <tuple>

#include "common.hpp"
#include "planview/angles.hpp"
#include "planview/box.hpp"
#include "planview/camera.hpp"
#include "planview/grid.hpp"

namespace planview::bindings {

namespace {

using CameraD = Camera<double>;
using GridD = PlanGrid<double>;
using ArrayD = py::array_t<double, py::array::c_style>;

void require_focal(double f) {
  if (!(f > 0.0 && std::isfinite(f))) throw py::value_error("f: must be finite and > 0");
}

/// A (..., k) float64 array check: the last axis must have k entries.
ArrayD as_points(const py::handle& obj, const char* name, py::ssize_t k) {
  ArrayD arr = as_float64(obj, name);
  if (arr.ndim() < 1 || arr.shape(arr.ndim() - 1) != k)
    throw py::value_error(std::string(name) + ": expected shape (..., " + std::to_string(k) + ")");
  return arr;
}

/// An (N, 5) float64 box array of finite values; an empty sequence counts as zero boxes.
ArrayD as_boxes(const py::handle& obj, const char* name) {
  ArrayD arr = as_float64(obj, name);
  if (arr.size() == 0 && arr.ndim() == 1) return ArrayD(std::vector<py::ssize_t>{0, 5});
  if (arr.ndim() != 2 || arr.shape(1) != 5)
    throw py::value_error(std::string(name) + ": expected shape (N, 5) of (x, y, yaw, length, width)");
  require_finite(arr, name);
  return arr;
}

std::vector<py::ssize_t> shape_of(const py::array& a) { return {a.shape(), a.shape() + a.ndim()}; }

GridD make_grid(std::pair<std::int64_t, std::int64_t> size, std::pair<double, double> x_range,
                std::pair<double, double> y_range, double ego_heading) {
  return GridD(size.first, size.second, x_range.first, x_range.second, y_range.first, y_range.second, ego_heading);
}

py::array_t<double> matrix_to_array(const Eigen::Matrix3d& m) {
  py::array_t<double> a({3, 3});
  auto v = a.mutable_unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v(i, j) = m(i, j);
  return a;
}

}  // namespace

void bind_geometry(py::module_& m) {
  m.attr("max_pixels_per_channel") = max_pixels_per_channel;

  // --- angles.hpp -----------------------------------------------------------
  m.def(
      "wrap_angle", [](py::object a) { return vectorized(&wrap_angle<double>, "angle")(a); }, py::arg("angle"),
      "Wrap angles (radians) to [0, 2*pi). Scalars or arrays; NaN stays NaN.");
  m.def(
      "angle_difference",
      [](py::object a, py::object b) { return vectorized(&angle_difference<double>, "a, b")(a, b); }, py::arg("a"),
      py::arg("b"), "The shortest signed angle from b to a, in (-pi, pi]. Broadcasts.");
  m.def(
      "compose_yaw",
      [](py::object theta_l, py::object x, py::object f) {
        return vectorized(
            [](double t, double xx, double ff) {
              require_focal(ff);
              return compose_yaw(t, xx, ff);
            },
            "theta_l, x, f")(theta_l, x, f);
      },
      py::arg("theta_l"), py::arg("x"), py::arg("f"),
      "The paper's global yaw wrap(theta_l - atan2(x, f)) from the local yaw theta_l of an object whose\n"
      "2D box centre lies x pixels right of the principal point, focal length f > 0 (pixels). Broadcasts.\n"
      "Raises ValueError if f <= 0.");
  m.def(
      "local_yaw",
      [](py::object theta, py::object x, py::object f) {
        return vectorized(
            [](double t, double xx, double ff) {
              require_focal(ff);
              return local_yaw(t, xx, ff);
            },
            "theta, x, f")(theta, x, f);
      },
      py::arg("theta"), py::arg("x"), py::arg("f"),
      "Inverse of compose_yaw: the local yaw wrap(theta + atan2(x, f)). Broadcasts. Raises ValueError if f <= 0.");
  m.def(
      "yaw_from_kitti", [](py::object a) { return vectorized(&yaw_from_kitti<double>, "angle")(a); }, py::arg("angle"),
      "Plan-view yaw (or local yaw) from a KITTI rotation_y (or alpha): wrap(-angle - pi/2), in [0, 2*pi).");
  m.def(
      "yaw_to_kitti", [](py::object a) { return vectorized(&yaw_to_kitti<double>, "yaw")(a); }, py::arg("yaw"),
      "KITTI rotation_y (or alpha) from a plan-view yaw (or local yaw), in [-pi, pi).");

  // --- camera.hpp -----------------------------------------------------------
  py::class_<CameraD>(m, "Camera",
                      "Pinhole intrinsics: focal length f > 0 and principal point (cx, cy), in pixels.\n"
                      "Camera frame as in KITTI: x right, y down, z forward.")
      .def(py::init<double, double, double>(), py::arg("f"), py::arg("cx"), py::arg("cy"),
           "A camera with focal length f (> 0) and principal point (cx, cy). Raises ValueError for f <= 0.")
      .def_static(
          "from_fov",
          [](double width, double hfov_deg, std::optional<double> height) {
            if (!(hfov_deg > 0.0 && hfov_deg < 180.0)) throw py::value_error("hfov_deg: must lie in (0, 180)");
            if (height && !(*height > 0.0)) throw py::value_error("height: must be > 0");
            return CameraD::from_fov(width, hfov_deg * pi_v<double> / 180.0, height.value_or(0.0));
          },
          py::arg("width"), py::arg("hfov_deg"), py::arg("height") = py::none(),
          "A camera for an image `width` pixels wide with horizontal field of view hfov_deg (degrees):\n"
          "f = (width/2) / tan(hfov/2), cx = width/2, cy = height/2 (0 when height is None).")
      .def_readonly("f", &CameraD::f, "Focal length, pixels.")
      .def_readonly("cx", &CameraD::cx, "Principal point column, pixels.")
      .def_readonly("cy", &CameraD::cy, "Principal point row, pixels.")
      .def(
          "horizontal_offset",
          [](const CameraD& c, py::object u) {
            return vectorized([&c](double uu) { return c.horizontal_offset(uu); }, "u")(u);
          },
          py::arg("u"), "The horizontal offset x = u - cx of image columns u. Broadcasts.")
      .def(
          "plan_position",
          [](const CameraD& c, py::object u, py::object depth) {
            auto X = vectorized([&c](double uu, double d) { return c.plan_position(uu, d).x(); }, "u, depth")(u, depth);
            auto Y = vectorized([](double, double d) { return d; }, "u, depth")(u, depth);
            return py::make_tuple(X, Y);
          },
          py::arg("u"), py::arg("depth"),
          "The paper's plan position (X, Y) = (depth (u - cx) / f, depth) of objects at image column u.\n"
          "Broadcasts; returns a tuple (X, Y).")
      .def(
          "image_column",
          [](const CameraD& c, py::object X, py::object Y) {
            return vectorized(
                [&c](double x, double y) {
                  if (!(y > 0.0)) throw py::value_error("Y: must be > 0 (in front of the camera)");
                  return c.image_column(x, y);
                },
                "X, Y")(X, Y);
          },
          py::arg("X"), py::arg("Y"), "Inverse of plan_position: the image column cx + f X / Y, Y > 0. Broadcasts.")
      .def("__repr__",
           [](const CameraD& c) {
             return "Camera(f=" + std::string(py::repr(py::float_(c.f))) +
                    ", cx=" + std::string(py::repr(py::float_(c.cx))) +
                    ", cy=" + std::string(py::repr(py::float_(c.cy))) + ")";
           })
      .def("__eq__",
           [](const CameraD& a, py::object other) -> py::object {
             if (!py::isinstance<CameraD>(other)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
             const CameraD& b = other.cast<const CameraD&>();
             return py::bool_(a.f == b.f && a.cx == b.cx && a.cy == b.cy);
           })
      .def("__hash__", [](const CameraD& c) { return py::hash(py::make_tuple(c.f, c.cx, c.cy)); })
      .def(py::pickle(
          [](const CameraD& c) { return py::make_tuple(c.f, c.cx, c.cy); },
          [](py::tuple t) { return CameraD(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>()); }));

  // --- box.hpp --------------------------------------------------------------
  m.def(
      "boxes_from_detections",
      [](const CameraD& cam, py::object u, py::object depth, py::object local_yaw_, py::object length,
         py::object width) {
        py::module_ np = py::module_::import("numpy");
        py::tuple args =
            py::make_tuple(as_float64(u, "u"), as_float64(depth, "depth"), as_float64(local_yaw_, "local_yaw"),
                           as_float64(length, "length"), as_float64(width, "width"));
        py::list b;
        try {
          b = np.attr("broadcast_arrays")(*args);
        } catch (py::error_already_set&) {
          throw py::value_error("u, depth, local_yaw, length, width: shapes do not broadcast");
        }
        const char* names[5] = {"u", "depth", "local_yaw", "length", "width"};
        std::vector<ArrayD> cols;
        for (int k = 0; k < 5; ++k) {
          ArrayD a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(np.attr("ravel")(b[k]));
          require_finite(a, names[k]);
          cols.push_back(a);
        }
        const py::ssize_t n = cols[0].size();
        for (py::ssize_t i = 0; i < n; ++i) {
          if (!(cols[1].data()[i] > 0.0)) throw py::value_error("depth: must be > 0");
          if (!(cols[3].data()[i] > 0.0)) throw py::value_error("length: must be > 0");
          if (!(cols[4].data()[i] > 0.0)) throw py::value_error("width: must be > 0");
        }
        ArrayD out(std::vector<py::ssize_t>{n, 5});
        double* o = out.mutable_data();
        for (py::ssize_t i = 0; i < n; ++i) {
          const Box<double> bx = box_from_detection(cam, cols[0].data()[i], cols[1].data()[i], cols[2].data()[i],
                                                    cols[3].data()[i], cols[4].data()[i]);
          o[5 * i + 0] = bx.x;
          o[5 * i + 1] = bx.y;
          o[5 * i + 2] = bx.yaw;
          o[5 * i + 3] = bx.length;
          o[5 * i + 4] = bx.width;
        }
        return out;
      },
      py::arg("camera"), py::arg("u"), py::arg("depth"), py::arg("local_yaw"), py::arg("length"), py::arg("width"),
      "The paper's plan-view boxes from monocular detections: 2D box centre column u (pixels), depth (m, > 0),\n"
      "local yaw theta_l (radians), length and width (m, > 0), broadcast together and flattened.\n"
      "Returns an (N, 5) float64 array of (x, y, yaw, length, width) with x, y = camera.plan_position(u, depth)\n"
      "and yaw = compose_yaw(local_yaw, u - cx, f).");
  m.def(
      "box_corners",
      [](py::object boxes) {
        ArrayD b = as_points(boxes, "boxes", 5);
        require_finite(b, "boxes");
        std::vector<py::ssize_t> shape = shape_of(b);
        shape.back() = 4;
        shape.push_back(2);
        ArrayD out(shape);
        const double* p = b.data();
        double* o = out.mutable_data();
        for (py::ssize_t i = 0; i < b.size() / 5; ++i) {
          const Box<double> bx{p[5 * i], p[5 * i + 1], p[5 * i + 2], p[5 * i + 3], p[5 * i + 4]};
          const auto c = bx.corners();
          for (int k = 0; k < 4; ++k) {
            o[8 * i + 2 * k] = c[k].x();
            o[8 * i + 2 * k + 1] = c[k].y();
          }
        }
        return out;
      },
      py::arg("boxes"),
      "Corners of boxes (..., 5) as (..., 4, 2): [x, y] + R(yaw) [+-width/2, +-length/2], counter-clockwise\n"
      "seen from above: front-right, front-left, rear-left, rear-right.");
  m.def(
      "box_contains",
      [](py::object boxes, py::object points) {
        ArrayD b = as_boxes(boxes, "boxes");
        ArrayD pts = as_points(points, "points", 2);
        require_finite(pts, "points");
        const py::ssize_t n = b.shape(0), k = pts.size() / 2;
        py::array_t<bool> out(std::vector<py::ssize_t>{n, k});
        bool* o = out.mutable_data();
        for (py::ssize_t i = 0; i < n; ++i) {
          const double* r = b.data() + 5 * i;
          const Box<double> bx{r[0], r[1], r[2], r[3], r[4]};
          for (py::ssize_t j = 0; j < k; ++j) o[i * k + j] = bx.contains(pts.data()[2 * j], pts.data()[2 * j + 1]);
        }
        return out;
      },
      py::arg("boxes"), py::arg("points"),
      "Closed containment test: an (N, M) bool array, True where point j of points (M, 2) lies inside or on box i.");

  // --- grid.hpp -------------------------------------------------------------
  py::class_<GridD>(m, "PlanGrid",
                    "A plan-view raster: size = (H, W) pixels over X in x_range = [x0, x1), Y in y_range = [y0, y1)\n"
                    "(metres). Row 0 is the far edge (Y = y1), column 0 the left edge (X = x0). The default is the\n"
                    "paper's 512 x 512 px over X in [-32, 32), Y in [0, 64): the ego at the bottom centre.\n"
                    "ego_heading (radians, counter-clockwise) turns ego-frame inputs about the ego (0, 0) into the\n"
                    "grid before drawing, in every renderer: the ego's heading gives the north-up view.")
      .def(py::init(&make_grid), py::arg("size") = std::make_pair(512, 512),
           py::arg("x_range") = std::make_pair(-32.0, 32.0), py::arg("y_range") = std::make_pair(0.0, 64.0),
           py::kw_only(), py::arg("ego_heading") = 0.0,
           "A grid of size (H, W) over x_range x y_range, inputs turned by ego_heading (radians,\n"
           "counter-clockwise; keyword only). Raises ValueError for sizes < 1, more than\n"
           "max_pixels_per_channel pixels, empty, inverted or non-finite ranges, pixels more than 1e6 times\n"
           "longer than wide, or a non-finite ego_heading.")
      .def_property_readonly(
          "size", [](const GridD& g) { return py::make_tuple(g.height, g.width); }, "(H, W) in pixels.")
      .def_property_readonly(
          "height", [](const GridD& g) { return g.height; }, "H, rows.")
      .def_property_readonly(
          "width", [](const GridD& g) { return g.width; }, "W, columns.")
      .def_property_readonly(
          "x_range", [](const GridD& g) { return py::make_tuple(g.x0, g.x1); }, "(x0, x1), metres.")
      .def_property_readonly(
          "y_range", [](const GridD& g) { return py::make_tuple(g.y0, g.y1); }, "(y0, y1), metres.")
      .def_property_readonly(
          "ego_heading", [](const GridD& g) { return g.ego_heading; },
          "Turn of ego-frame inputs into the grid, radians counter-clockwise (0: as given).\n"
          "x_range, y_range and the pixel maps are in the grid's (turned) frame.")
      .def_property_readonly(
          "pixel_size", [](const GridD& g) { return py::make_tuple(g.pixel_height(), g.pixel_width()); },
          "(metres per row, metres per column).")
      .def(
          "plan_to_pixel",
          [](const GridD& g, py::object xy) {
            ArrayD a = as_points(xy, "xy", 2);
            ArrayD out(shape_of(a));
            const double* p = a.data();
            double* o = out.mutable_data();
            for (py::ssize_t i = 0; i < a.size() / 2; ++i) {
              const auto rc = g.plan_to_pixel(p[2 * i], p[2 * i + 1]);
              o[2 * i] = rc.x();
              o[2 * i + 1] = rc.y();
            }
            return out;
          },
          py::arg("xy"),
          "Plan points (..., 2) of (X, Y) to continuous pixel coordinates (..., 2) of (row, col); pixel centres\n"
          "sit on integers, so np.floor(rc + 0.5) gives the pixel index.")
      .def(
          "pixel_to_plan",
          [](const GridD& g, py::object rc) {
            ArrayD a = as_points(rc, "rc", 2);
            ArrayD out(shape_of(a));
            const double* p = a.data();
            double* o = out.mutable_data();
            for (py::ssize_t i = 0; i < a.size() / 2; ++i) {
              const auto xy = g.pixel_to_plan(p[2 * i], p[2 * i + 1]);
              o[2 * i] = xy.x();
              o[2 * i + 1] = xy.y();
            }
            return out;
          },
          py::arg("rc"), "Continuous pixel coordinates (..., 2) of (row, col) to plan points (..., 2) of (X, Y).")
      .def_property_readonly(
          "raster_from_plan", [](const GridD& g) { return matrix_to_array(g.raster_from_plan()); },
          "(3, 3) affine matrix from homogeneous plan points (X, Y, 1) to image points\n"
          "(col, row, 1): OpenCV's (x, y) order, pixel centres on integers.")
      .def_property_readonly(
          "plan_from_raster", [](const GridD& g) { return matrix_to_array(g.plan_from_raster()); },
          "(3, 3) inverse of raster_from_plan: (col, row, 1) to (X, Y, 1).")
      .def("__eq__",
           [](const GridD& a, py::object other) -> py::object {
             if (!py::isinstance<GridD>(other)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
             const GridD& b = other.cast<const GridD&>();
             return py::bool_(a.height == b.height && a.width == b.width && a.x0 == b.x0 && a.x1 == b.x1 &&
                              a.y0 == b.y0 && a.y1 == b.y1 && a.ego_heading == b.ego_heading);
           })
      .def("__hash__",
           [](const GridD& g) {
             return g.ego_heading == 0.0  // the hash of grids made before ego_heading existed
                        ? py::hash(py::make_tuple(g.height, g.width, g.x0, g.x1, g.y0, g.y1))
                        : py::hash(py::make_tuple(g.height, g.width, g.x0, g.x1, g.y0, g.y1, g.ego_heading));
           })
      .def("__repr__",
           [](const GridD& g) {
             return "PlanGrid(size=(" + std::to_string(g.height) + ", " + std::to_string(g.width) + "), x_range=(" +
                    std::string(py::repr(py::float_(g.x0))) + ", " + std::string(py::repr(py::float_(g.x1))) +
                    "), y_range=(" + std::string(py::repr(py::float_(g.y0))) + ", " +
                    std::string(py::repr(py::float_(g.y1))) + ")" +
                    (g.ego_heading != 0.0 ? ", ego_heading=" + std::string(py::repr(py::float_(g.ego_heading))) : "") +
                    ")";
           })
      .def(py::pickle(
          [](const GridD& g) { return py::make_tuple(g.height, g.width, g.x0, g.x1, g.y0, g.y1, g.ego_heading); },
          [](py::tuple t) {  // 6 entries: pickled before ego_heading existed
            if (t.size() != 6 && t.size() != 7) throw py::value_error("PlanGrid: bad pickle state");
            return GridD(t[0].cast<std::int64_t>(), t[1].cast<std::int64_t>(), t[2].cast<double>(), t[3].cast<double>(),
                         t[4].cast<double>(), t[5].cast<double>(), t.size() == 7 ? t[6].cast<double>() : 0.0);
          }));
}

}  // namespace planview::bindings
