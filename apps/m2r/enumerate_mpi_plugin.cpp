// libm2r_mpi.so: the only piece of m2r that links MPI (OpenMPI from Debian). m2r loads it with dlopen when
// it runs under mpirun (apps/m2r/enumerate_mpi.hpp).
#include <mpi.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "enumerate_mpi.hpp"

namespace {

int init() {
  int ready = 0;
  MPI_Initialized(&ready);
  if (ready) return 0;
  return MPI_Init(nullptr, nullptr) == MPI_SUCCESS ? 0 : 1;
}

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

// Lengths first (as long long), then the bytes in chunks below INT_MAX, since MPI counts are ints.
int gather(const char* data, long long len, char** out, long long** lens) {
  const int me = rank(), n = size();
  std::vector<long long> all(static_cast<size_t>(n), 0);
  if (MPI_Gather(&len, 1, MPI_LONG_LONG, all.data(), 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD) != MPI_SUCCESS) return 1;
  const long long chunk = 1 << 30;
  if (me != 0) {
    for (long long at = 0; at < len; at += chunk) {
      const int c = static_cast<int>(std::min(chunk, len - at));
      if (MPI_Send(data + at, c, MPI_CHAR, 0, 7, MPI_COMM_WORLD) != MPI_SUCCESS) return 1;
    }
    *out = nullptr;
    *lens = nullptr;
    return 0;
  }
  long long total = 0;
  for (long long l : all) total += l;
  char* buf = static_cast<char*>(std::malloc(static_cast<size_t>(total) + 1));
  auto* lv = static_cast<long long*>(std::malloc(sizeof(long long) * static_cast<size_t>(n)));
  if (!buf || !lv) return 1;
  long long at = 0;
  for (int r = 0; r < n; ++r) {
    lv[r] = all[static_cast<size_t>(r)];
    if (r == 0) {
      if (len) std::memcpy(buf, data, static_cast<size_t>(len));
    } else {
      for (long long got = 0; got < all[static_cast<size_t>(r)]; got += chunk) {
        const int c = static_cast<int>(std::min(chunk, all[static_cast<size_t>(r)] - got));
        if (MPI_Recv(buf + at + got, c, MPI_CHAR, r, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE) != MPI_SUCCESS) return 1;
      }
    }
    at += all[static_cast<size_t>(r)];
  }
  *out = buf;
  *lens = lv;
  return 0;
}

int barrier() { return MPI_Barrier(MPI_COMM_WORLD) == MPI_SUCCESS ? 0 : 1; }
int abortAll(int code) { return MPI_Abort(MPI_COMM_WORLD, code); }
int finalize() {
  int done = 0;
  MPI_Finalized(&done);
  return done ? 0 : MPI_Finalize();
}
void release(void* p) { std::free(p); }

const M2rMpiApi kApi{1, init, rank, size, gather, barrier, abortAll, finalize, release};

}  // namespace

extern "C" const M2rMpiApi* m2r_mpi_api(void) { return &kApi; }
