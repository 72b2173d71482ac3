#include "enumerate_mpi.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "m2r/topology/errors.hpp"

namespace m2r::cli::enumerate {

namespace {

class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  int localSize() const override { return 1; }
  std::vector<std::string> gather(const std::string& mine) override { return {mine}; }
  void barrier() override {}
  [[noreturn]] void abort(int code) override { std::_Exit(code); }
};

class MpiPlugin final : public Communicator {
 public:
  MpiPlugin(void* handle, const M2rMpiApi* api) : handle_(handle), api_(api) {
    if (api_->init() != 0) throw std::runtime_error("MPI_Init failed");
    rank_ = api_->rank();
    size_ = api_->size();
    const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
    local_ = local ? std::max(1, std::atoi(local)) : 1;
  }
  ~MpiPlugin() override {
    api_->finalize();
    // The handle stays open: MPI may keep threads that run its code until exit.
    (void)handle_;
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int localSize() const override { return local_; }
  std::vector<std::string> gather(const std::string& mine) override {
    char* out = nullptr;
    long long* lens = nullptr;
    if (api_->gather(mine.data(), static_cast<long long>(mine.size()), &out, &lens) != 0)
      throw std::runtime_error("MPI gather failed");
    std::vector<std::string> all;
    if (rank_ == 0) {
      long long at = 0;
      for (int r = 0; r < size_; ++r) {
        all.emplace_back(out + at, static_cast<size_t>(lens[r]));
        at += lens[r];
      }
      api_->release(out);
      api_->release(lens);
    }
    return all;
  }
  void barrier() override {
    if (api_->barrier() != 0) throw std::runtime_error("MPI barrier failed");
  }
  [[noreturn]] void abort(int code) override {
    api_->abort(code);
    std::_Exit(code);
  }

 private:
  void* handle_;
  const M2rMpiApi* api_;
  int rank_ = 0, size_ = 1, local_ = 1;
};

std::string executableDir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

}  // namespace

std::unique_ptr<Communicator> makeCommunicator() {
  if (!std::getenv("OMPI_COMM_WORLD_SIZE")) return std::make_unique<SingleProcess>();
  // The build tree keeps the plugin next to m2r (build/bin); an installed m2r finds it in the library folder
  // relative to its own (PREFIX/bin -> PREFIX/lib/m2r, M2R_MPI_PLUGIN_DIR from apps/m2r/CMakeLists.txt).
  const std::string dir = executableDir();
  std::string path, why;
  void* handle = nullptr;
  for (const std::string& candidate : {dir + "/libm2r_mpi.so", dir + "/" M2R_MPI_PLUGIN_DIR "/libm2r_mpi.so"}) {
    std::error_code ec;
    if (!std::filesystem::exists(candidate, ec)) continue;
    path = candidate;
    handle = dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (handle) break;
    const char* e = dlerror();
    why = e ? e : "unknown error";
  }
  if (!handle) {
    if (path.empty()) {
      path = dir + "/" M2R_MPI_PLUGIN_DIR "/libm2r_mpi.so";
      why = "not found (looked next to m2r and in " + path + ")";
    }
    throw InputError(path, 0, "running under mpirun (OMPI_COMM_WORLD_SIZE is set) but the MPI plugin cannot be loaded: " + why +
                                  " (build m2r with libopenmpi-dev installed)");
  }
  using ApiFn = const M2rMpiApi* (*)();
  auto fn = reinterpret_cast<ApiFn>(dlsym(handle, "m2r_mpi_api"));
  if (!fn || !fn() || fn()->version != 1) throw InputError(path, 0, "not an m2r MPI plugin of version 1");
  return std::make_unique<MpiPlugin>(handle, fn());
}

}  // namespace m2r::cli::enumerate
