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

}  // namespace div2a
