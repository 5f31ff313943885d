// Volumes the project makes itself, so that tests and the main job need no download.
#pragma once

#include <cstdint>

#include "common/volume.hpp"

namespace div2a {

// Independent uniform values and segments: the hardest case for the arithmetic.
Volume make_random_volume(int clen, std::uint32_t seed);
// A band-limited field (a few low-frequency waves): the case gradients are meant for.
Volume make_smooth_volume(int clen, std::uint32_t seed);
// A solid sphere with a smooth edge, segment 1 inside and 0 outside.
Volume make_sphere_volume(int clen);
// A head-like phantom of nested ellipsoids, each tissue with its own segment number:
// 0 air, 1 skin and soft tissue, 2 skull, 3 brain, 4 ventricles, 5 eyes (docs/rendering.md).
Volume make_head_phantom(int clen);
// The Marschner-Lobb test signal (f_M = 6, alpha = 0.25) scaled into 12 bits; segment 1 where the
// signal is above one half.
Volume make_marschner_lobb(int clen);

}  // namespace div2a
