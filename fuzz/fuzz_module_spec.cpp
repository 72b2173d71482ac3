// libFuzzer target: the module-type reader (parseModuleSpec, topology/include/m2r/topology/module_spec.hpp)
// on any bytes. Rejected input must raise m2r::InputError; anything else that escapes, a sanitizer report, a
// crash or a hang is a bug. An accepted module has the one active face the loader guarantees.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/module_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const m2r::ModuleSpec spec = m2r::parseModuleSpec(text, "fuzz-module.yaml");
    int active = 0;
    for (const auto& f : spec.faces) active += f.role == m2r::FaceRole::Active;
    if (active != 1) std::abort();
    if (spec.faces[static_cast<size_t>(spec.activeFace())].role != m2r::FaceRole::Active) std::abort();
  } catch (const m2r::InputError&) {
    // expected
  }
  return 0;
}
