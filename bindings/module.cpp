// The extension module planview._core: one file per area, joined here.
#include "common.hpp"

#include "planview/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "planview's compiled core: geometry and the plan-view rasterizer (C++, header-only).";
  m.attr("__version__") = PLANVIEW_VERSION_STRING;
  planview::bindings::bind_geometry(m);
  planview::bindings::bind_raster(m);
  planview::bindings::bind_metrics(m);
  planview::bindings::bind_front_depth(m);
  planview::bindings::bind_layers(m);
  planview::bindings::bind_diff(m);
}
