#pragma once
// Scale-out of `m2r enumerate` over MPI without making m2r depend on MPI at run time.
//
// m2r itself never links libmpi. When it runs under mpirun (OMPI_COMM_WORLD_SIZE is set, OpenMPI's
// launcher variable), it loads the plugin libm2r_mpi.so from the folder of the m2r executable (build tree)
// or from the installed library folder relative to it (PREFIX/lib/m2r for PREFIX/bin/m2r) with
// dlopen(RTLD_NOW | RTLD_GLOBAL) and talks to MPI through the small C table below. A plain `m2r enumerate`
// loads nothing. docs/enumeration.md §7 describes the protocol.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

extern "C" {
/// The plugin's functions (C ABI, version 1). Every function returns 0 on success.
struct M2rMpiApi {
  int version;
  int (*init)(void);
  int (*rank)(void);
  int (*size)(void);
  /// Every rank passes `len` bytes; on rank 0 `*out` receives (malloc) all ranks' bytes concatenated in rank
  /// order and `*lens` (malloc) the length of each; elsewhere both stay null.
  int (*gather)(const char* data, long long len, char** out, long long** lens);
  int (*barrier)(void);
  int (*abort)(int code);
  int (*finalize)(void);
  void (*release)(void* buffer);
};
/// Exported by the plugin.
const M2rMpiApi* m2r_mpi_api(void);
}

namespace m2r::cli::enumerate {

/// The processes of one run: rank 0 of 1 without MPI.
class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Ranks on this host (to share its cores), 1 without MPI.
  virtual int localSize() const = 0;
  /// Gathers one string per rank at rank 0 (in rank order); other ranks get an empty vector.
  virtual std::vector<std::string> gather(const std::string& mine) = 0;
  virtual void barrier() = 0;
  /// Ends every process at once (after an error on one rank) with `code`.
  [[noreturn]] virtual void abort(int code) = 0;
};

/// The single-process communicator, or the MPI one when running under mpirun. Throws InputError when
/// running under mpirun but the plugin cannot be loaded (with dlerror's message).
std::unique_ptr<Communicator> makeCommunicator();

}  // namespace m2r::cli::enumerate
