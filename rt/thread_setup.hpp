#pragma once
// Real-time setup of the calling thread (scheduling policy, priority, nice, CPU affinity, name)
// and of the process (mlockall, stack pre-faulting). Every step falls back cleanly when the
// process lacks the privilege (CAP_SYS_NICE / RLIMIT_RTPRIO, CAP_IPC_LOCK / RLIMIT_MEMLOCK) and
// the report says what was obtained, so the daemon can print it and keep running.
#include <cstddef>

namespace galibr::rt {

enum class SchedPolicy { kOther, kFifo };

struct ThreadConfig {
  const char* name = "";          // <= 15 characters shown by top/ps (truncated otherwise)
  SchedPolicy policy = SchedPolicy::kOther;
  int priority = 0;               // SCHED_FIFO 1..99 (ignored for kOther)
  int nice = 0;                   // SCHED_OTHER niceness (e.g. +5 for the refinement thread)
  int cpu = -1;                   // pin to this CPU; -1 = leave the affinity alone
  std::size_t prefault_stack_bytes = 64 * 1024;  // touched once at setup (0 = skip)
};

struct ThreadReport {
  bool fifo = false;              // SCHED_FIFO obtained
  int priority = 0;               // the FIFO priority obtained (0 when SCHED_OTHER)
  bool nice_applied = false;
  bool pinned = false;            // affinity applied
  int sched_errno = 0;            // why FIFO (or nice) was refused (EPERM = no privilege)
  int affinity_errno = 0;
  char text[192] = {};            // one-line summary, e.g. "can: SCHED_FIFO 80, cpu 1"
};

// Applies `config` to the calling thread. Never throws, never aborts.
ThreadReport apply_thread_config(const ThreadConfig& config);

struct MemoryLockReport {
  bool locked = false;
  int error = 0;       // errno of mlockall when it failed
  char text[128] = {};
};

// mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT), or without ONFAULT on kernels that lack it; on
// failure reports why and leaves memory unlocked.
MemoryLockReport lock_memory();

// munlockall (for tests and orderly shutdown).
void unlock_memory();

// Writes `bytes` of the current stack once so its pages are resident before the loop starts.
void prefault_stack(std::size_t bytes);

// Lets the calling thread run on every online CPU again (undoes a pin).
void allow_all_cpus();

// Number of CPUs the calling thread may run on (sched_getaffinity), >= 1.
int available_cpus();

}  // namespace galibr::rt
