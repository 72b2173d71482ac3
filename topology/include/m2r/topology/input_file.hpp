#pragma once
// The one function through which m2r reads a user's file (assemblies, modules, trajectories).
#include <cstddef>
#include <string>

namespace m2r {

/// Largest file readInputFile accepts by default: 64 MiB (docs/assembly-format.md, "Limits").
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{64} << 20;

/// The whole content of the regular file `path`. Refuses at once, without blocking, anything else (a
/// folder, a FIFO, a device such as /dev/zero), a file larger than `max_bytes`, and any file the system
/// cannot open or read; each as an InputError naming the path, `what` the file is ("assembly file") and
/// the reason given by the system.
std::string readInputFile(const std::string& path, const std::string& what, std::size_t max_bytes = kMaxInputFileBytes);

}  // namespace m2r
