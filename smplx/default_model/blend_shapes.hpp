#pragma once
// The default model's shape and expression directions, per vertex.
#include "smplx/default_model/surface.hpp"

namespace vkm::smplx::default_model {

// ---- Per-vertex fields ----
double gaussian(const Vec3& p, const Vec3& c, double sigma);

// Expression direction e at a head vertex (displacement per unit coefficient).
Vec3 expression_displacement(int e, const Vertex& v, double jaw_weight);

// Shape direction l at a vertex (displacement per unit beta, about one
// standard deviation of adults).
Vec3 shape_displacement(int l, const Vertex& v);

}  // namespace vkm::smplx::default_model
