#pragma once
// What the machine offers a run now: the cores it may use and how many of them are idle (the DEM's
// thread team and a sweep's default number of jobs).

namespace vibroheap {

// The CPUs this process may run on (its affinity mask: taskset, a batch system's allocation).
int usable_cores();
// Idle capacity, in cores, of those CPUs, sampled from /proc/stat over `seconds`; usable_cores()
// where /proc/stat cannot be read.
double free_cores(double seconds = 0.05);

}  // namespace vibroheap
