// planview: the whole header-only library.
#pragma once

#include "planview/angles.hpp"
#include "planview/box.hpp"
#include "planview/camera.hpp"
#include "planview/grid.hpp"
#include "planview/metrics.hpp"
#include "planview/raster/box_spans.hpp"
#include "planview/raster/coverage.hpp"
#include "planview/raster/coverage_grad.hpp"
#include "planview/raster/dispatch.hpp"
#include "planview/raster/batch.hpp"
#include "planview/raster/front_depth.hpp"
#include "planview/raster/polygon.hpp"
#include "planview/raster/polyline.hpp"
#include "planview/raster/render.hpp"
#include "planview/raster/values.hpp"
#include "planview/version.hpp"
