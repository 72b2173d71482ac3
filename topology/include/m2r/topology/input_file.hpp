#pragma once
// The one function through which m2r reads a user's file (assemblies, modules, trajectories).
#include <cstddef>
#include <string>

namespace m2r {

/// Largest file readInputFile accepts by default (trajectory CSVs): 64 MiB (docs/assembly-format.md, "Limits").
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{64} << 20;
/// Largest assembly or module file: 16 MiB. yaml-cpp holds about 75 bytes per byte of text (530 MB for the
/// 7 MB file of a 100 000-module chain), so this bounds a load to about 1.2 GB.
inline constexpr std::size_t kMaxYamlFileBytes = std::size_t{16} << 20;

/// The whole content of the regular file `path`. Refuses at once, without blocking, anything else (a
/// folder, a FIFO, a device such as /dev/zero), a file larger than `max_bytes`, and any file the system
/// cannot open or read; each as an InputError naming the path, `what` the file is ("assembly file") and
/// the reason given by the system.
std::string readInputFile(const std::string& path, const std::string& what, std::size_t max_bytes = kMaxInputFileBytes);

}  // namespace m2r
