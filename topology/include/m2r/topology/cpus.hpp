#pragma once
// How many CPUs this process may use, for default thread counts.
namespace m2r {

/// The CPUs this process may run on: the CPUs of its affinity mask (sched_getaffinity; taskset, numactl,
/// container cpusets), further limited by a cgroup CPU quota where one is set (cgroup v2 `cpu.max`, v1
/// `cpu.cfs_quota_us / cpu.cfs_period_us`, rounded up). Falls back to std::thread::hardware_concurrency()
/// when neither can be read. At least 1.
int usableCpuCount();

}  // namespace m2r
