#pragma once
// vkmocap's own body model in the exact SMPL-X layout (10,475 vertices,
// 20,908 faces, 55 joints on the SMPL-X kinematic tree), generated
// procedurally and deterministically, so that everything runs without the
// licensed official file. The body is built from generalized cylinders
// ("tubes") along the bones of an adult of about 1.70 m: torso, head, arms
// ending in palms, legs, feet and five three-jointed fingers per hand,
// stitched into one surface. Skinning weights blend neighbouring bones
// across each joint; shape directions change height, girth, leg and arm
// length, shoulder and hip width, belly, head size, chest depth and torso
// length; expression directions open the jaw and move mouth, brows, eyes,
// cheeks and nose; pose correctives bulge bent joints; hand PCA components
// are curl, spread, thumb opposition, pointing...; landmarks sit on the face.
#include <string>

#include "smplx/model.hpp"

namespace vkm::smplx {

// Names of the 10 shape and 10 expression directions of the default model.
extern const char* const kDefaultShapeNames[10];
extern const char* const kDefaultExpressionNames[10];

Model make_default_model();

// Writes a model in the official .npz layout (v1.0 style: 10 shape and 10
// expression columns in `shapedirs`), float32 arrays.
void save_model(const Model& model, const std::string& path);

}  // namespace vkm::smplx
