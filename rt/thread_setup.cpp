#include "rt/thread_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace galibr::rt {

void prefault_stack(std::size_t bytes) {
  if (bytes == 0) return;
  constexpr std::size_t kChunk = 4096;
  // Recursion-free: one volatile array on this frame, touched per page.
  const std::size_t n = bytes > 512 * 1024 ? 512 * 1024 : bytes;
  volatile unsigned char* area = static_cast<volatile unsigned char*>(__builtin_alloca(n));
  for (std::size_t i = 0; i < n; i += kChunk) area[i] = 0;
  area[n - 1] = 0;
}

ThreadReport apply_thread_config(const ThreadConfig& config) {
  ThreadReport report;
  if (config.name && config.name[0] != '\0') {
    char name[16];
    std::snprintf(name, sizeof name, "%s", config.name);
    pthread_setname_np(pthread_self(), name);
  }
  if (config.policy == SchedPolicy::kFifo) {
    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    sched_param param{};
    param.sched_priority = config.priority < lo ? lo : (config.priority > hi ? hi : config.priority);
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (rc == 0) {
      report.fifo = true;
      report.priority = param.sched_priority;
    } else {
      report.sched_errno = rc;
    }
  } else {
    // Lowering to SCHED_OTHER is always permitted (undoes an earlier FIFO setting).
    sched_param param{};
    param.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
  }
  if (config.policy == SchedPolicy::kOther && config.nice != 0) {
    const pid_t tid = static_cast<pid_t>(syscall(SYS_gettid));
    if (setpriority(PRIO_PROCESS, static_cast<id_t>(tid), config.nice) == 0) {
      report.nice_applied = true;
    } else {
      report.sched_errno = errno;
    }
  }
  if (config.cpu >= 0) {
    if (config.cpu >= CPU_SETSIZE) {
      report.affinity_errno = EINVAL;
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(config.cpu, &set);
      const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
      if (rc == 0) report.pinned = true;
      else report.affinity_errno = rc;
    }
  }
  prefault_stack(config.prefault_stack_bytes);

  char sched[96];
  if (config.policy == SchedPolicy::kFifo) {
    if (report.fifo) std::snprintf(sched, sizeof sched, "SCHED_FIFO %d", report.priority);
    else std::snprintf(sched, sizeof sched, "SCHED_OTHER (SCHED_FIFO %d refused: %s)", config.priority,
                       std::strerror(report.sched_errno));
  } else if (config.nice != 0) {
    if (report.nice_applied) std::snprintf(sched, sizeof sched, "SCHED_OTHER nice %+d", config.nice);
    else std::snprintf(sched, sizeof sched, "SCHED_OTHER (nice %+d refused: %s)", config.nice,
                       std::strerror(report.sched_errno));
  } else {
    std::snprintf(sched, sizeof sched, "SCHED_OTHER");
  }
  char cpu[64];
  if (config.cpu < 0) std::snprintf(cpu, sizeof cpu, "any cpu");
  else if (report.pinned) std::snprintf(cpu, sizeof cpu, "cpu %d", config.cpu);
  else std::snprintf(cpu, sizeof cpu, "cpu %d refused: %s", config.cpu, std::strerror(report.affinity_errno));
  std::snprintf(report.text, sizeof report.text, "%s: %s, %s", config.name ? config.name : "?", sched, cpu);
  return report;
}

MemoryLockReport lock_memory() {
  MemoryLockReport report;
  // MCL_ONFAULT (Linux >= 4.4): pages are locked as they are first touched instead of all at once.
  // Plain MCL_CURRENT|MCL_FUTURE makes every mapped page resident, including the unused parts of
  // every shared library OpenCV pulls in (GDAL, ICU data, codecs) and whole 8 MiB thread stacks:
  // measured 372 MB peak RSS for galibrd on the quadruped replay against 158 MB unlocked. With
  // ONFAULT what the pools, rings and warmed-up paths touched stays locked, which is what the
  // real-time threads need (their stacks are prefaulted at thread start).
#ifdef MCL_ONFAULT
  if (mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT) == 0) {
    report.locked = true;
    std::snprintf(report.text, sizeof report.text, "memory locked (mlockall current+future, on fault)");
    return report;
  }
#endif
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    report.locked = true;
    std::snprintf(report.text, sizeof report.text, "memory locked (mlockall current+future)");
  } else {
    report.error = errno;
    std::snprintf(report.text, sizeof report.text, "memory NOT locked: mlockall failed: %s",
                  std::strerror(report.error));
  }
  return report;
}

void unlock_memory() { munlockall(); }

void allow_all_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  for (long i = 0; i < n && i < CPU_SETSIZE; ++i) CPU_SET(static_cast<int>(i), &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  const int n = CPU_COUNT(&set);
  return n > 0 ? n : 1;
}

}  // namespace galibr::rt
