// Private to host/rotators: the Hamlib in-process backend (rotator_hamlib.cpp) and the lazo board
// over its native link (rotator_lazo.cpp) for open_rotator.
#pragma once

#include <chrono>
#include <memory>
#include <string_view>

#include "lazo/host/rotators/rotator.hpp"

namespace lazo::host::detail {

// spec: "MODEL[:DEVICE[:SPEED]]" (after "hamlib:").
// verbose: Hamlib's debug trace (RIG_DEBUG_TRACE) on stderr; otherwise its debug level is off.
std::unique_ptr<Rotator> open_hamlib_rotator(std::string_view spec,
                                             std::chrono::milliseconds timeout, bool verbose);

// spec: "DEVICE[:BAUD]" (after "lazo:", tcp false) or "HOST:PORT" (after "lazo-tcp:", tcp true).
std::unique_ptr<Rotator> open_lazo_rotator(std::string_view spec, bool tcp,
                                           std::chrono::milliseconds timeout);

}  // namespace lazo::host::detail
