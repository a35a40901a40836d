#pragma once
// The reference renderer's transfer function (M4, docs/model.md "Transfer function"), evaluated
// from the control points in double precision by code of its own: the OpenCL renderer's table
// (common/transfer_function.cpp) is checked against it, not shared with it.
#include "common/transfer_function.h"
#include "common/volume.h"

#include <glm/glm.hpp>
#include <vector>

namespace keylight::reference {

/// RGBA at the table nodes f_i = i/(N-1) (M4's table, blended linearly by detail::classify).
using TransferTable = std::vector<glm::dvec4>;

/// Colour at x (in the points' units), as vtkColorTransferFunction 9.1 evaluates it in the
/// function's colour space; the end colours hold outside the points.
glm::dvec3 colourAt(const TransferFunction& tf, double x);
/// Opacity at x, as vtkPiecewiseFunction evaluates it (midpoint, sharpness); clamped at the ends.
double opacityAt(const TransferFunction& tf, double x);
/// The entries at f_i, x_i = lo + f_i (hi - lo) for data-value points (f_i for normalized ones).
TransferTable transferTable(const TransferFunction& tf, glm::dvec2 window, int entries);
/// transferTable at the volume's window with kTransferTableSize entries: what both renderers use.
TransferTable transferTable(const TransferFunction& tf, const Volume& volume);
/// A table given as entries (tests that build a table by hand), widened to double.
TransferTable fromSharedTable(const std::vector<glm::vec4>& table);

} // namespace keylight::reference
