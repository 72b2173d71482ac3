#pragma once
// Where a test finds the repository and the build tree. The paths live in one generated source file
// (cmake/test_paths.cpp.in, compiled into m2r_test_paths) and not in -D flags, so that a test object does not
// depend on the folder the clone sits in: ccache (CCACHE_BASEDIR) then serves it to a clone at another path.
// cmake/M2rHelpers.cmake force-includes this header into every test (-include).
namespace m2r::test {
const char* sourceDir();  ///< the repository root (PROJECT_SOURCE_DIR)
const char* binaryDir();  ///< the build tree (PROJECT_BINARY_DIR)
}  // namespace m2r::test

#define M2R_SOURCE_DIR (::m2r::test::sourceDir())
#define M2R_BINARY_DIR (::m2r::test::binaryDir())
