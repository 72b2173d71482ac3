#include "m2r/topology/cpus.hpp"

#include <sched.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace m2r {

namespace {

// CPUs of the affinity mask, 0 if it cannot be read.
int affinityCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return 0;
  return CPU_COUNT(&set);
}

// ceil(quota / period) of one cgroup v2 `cpu.max` file ("max 100000" or "150000 100000"), 0 for no limit.
int cpuMaxQuota(const std::string& file) {
  std::ifstream in(file);
  std::string quota;
  double period = 0;
  if (!(in >> quota >> period) || quota == "max" || !(period > 0)) return 0;
  try {
    const double q = std::stod(quota);
    return q > 0 ? std::max(1, static_cast<int>(std::ceil(q / period))) : 0;
  } catch (const std::exception&) {
    return 0;
  }
}

// cgroup v1: cpu.cfs_quota_us (-1 for no limit) over cpu.cfs_period_us, 0 for no limit.
int cfsQuota(const std::string& dir) {
  std::ifstream q(dir + "/cpu.cfs_quota_us"), p(dir + "/cpu.cfs_period_us");
  double quota = 0, period = 0;
  if (!(q >> quota) || !(p >> period) || !(quota > 0) || !(period > 0)) return 0;
  return std::max(1, static_cast<int>(std::ceil(quota / period)));
}

// The smallest quota of this process's cgroup and its ancestors, 0 when none is set.
int cgroupQuota() {
  std::ifstream in("/proc/self/cgroup");
  int best = 0;
  auto take = [&](int q) {
    if (q > 0 && (best == 0 || q < best)) best = q;
  };
  for (std::string line; std::getline(in, line);) {
    // "hierarchy-id:controllers:path"
    const size_t a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1);
    std::string path = line.substr(b + 1);
    for (;;) {
      if (controllers.empty()) {
        take(cpuMaxQuota("/sys/fs/cgroup" + path + "/cpu.max"));
      } else if (("," + controllers + ",").find(",cpu,") != std::string::npos) {
        take(cfsQuota("/sys/fs/cgroup/cpu" + path));
        take(cfsQuota("/sys/fs/cgroup/cpu,cpuacct" + path));
      }
      if (path.empty() || path == "/") break;
      const size_t slash = path.rfind('/');
      path = slash == 0 || slash == std::string::npos ? "/" : path.substr(0, slash);
    }
  }
  return best;
}

}  // namespace

int usableCpuCount() {
  int n = affinityCpus();
  if (n <= 0) n = static_cast<int>(std::thread::hardware_concurrency());
  const int quota = cgroupQuota();
  if (quota > 0) n = n > 0 ? std::min(n, quota) : quota;
  return std::max(1, n);
}

}  // namespace m2r
