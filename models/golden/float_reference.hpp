// Floating-point reference (GLM, double): the exact values the fixed-point datapath approximates.
// Used only to bound the fixed-point error (docs/arithmetic.md), never for bit-exact checks.
#pragma once

#include <glm/vec3.hpp>

#include "common/formats.hpp"
#include "common/volume.hpp"

namespace golden {

// Trilinear interpolation in double at a real point; voxels outside the cube are zero.
double float_trilinear(const div2a::Volume& v, const glm::dvec3& p);
// Central differences of the interpolated field at distance 1 (3.3): G(+1) - G(-1) per axis.
glm::dvec3 float_gradient(const div2a::Volume& v, const glm::dvec3& p);
// The unit vector along the gradient; zero for a zero gradient.
glm::dvec3 float_normal(const div2a::Volume& v, const glm::dvec3& p);

glm::dvec3 to_real(const div2a::FixedPoint3& p);

}  // namespace golden
