// libFuzzer target: the assembly reader (parseAssembly, topology/include/m2r/topology/assembly.hpp) on any
// bytes. A file it rejects must raise m2r::InputError; any other exception, a sanitizer report, a crash or a
// hang is a bug. An accepted assembly must satisfy the invariants the loader promises (checked below).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "m2r/topology/assembly.hpp"
#include "m2r/topology/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // Named as a file in examples/assemblies/ so that the seeds' relative `module:` paths resolve.
    const m2r::Assembly a = m2r::parseAssembly(text, M2R_SOURCE_DIR "/examples/assemblies/fuzz-input.yaml");
    const size_t n = a.ids.size();
    if (n == 0 || a.base < 0 || static_cast<size_t>(a.base) >= n) std::abort();
    if (a.tree_connections.size() + a.loop_connections.size() != a.connections.size()) std::abort();
    if (a.tree_connections.size() != n - 1) std::abort();  // connected: a spanning tree reaches every module
    if (a.cells.size() != n || a.T_base_module0.size() != n) std::abort();
  } catch (const m2r::InputError&) {
    // expected: the message names the file and line
  }
  return 0;
}
