#include "pivot/mesh/thread_priority.h"

#include <pthread.h>

#include <cstring>
#include <stdexcept>
#include <system_error>

namespace pivot::mesh {

ScopedRealtimePriority::ScopedRealtimePriority(int priority, bool enabled) {
  if (!enabled) return;
  if (priority < sched_get_priority_min(SCHED_FIFO) || priority > sched_get_priority_max(SCHED_FIFO)) {
    error_ = "SCHED_FIFO priority " + std::to_string(priority) + " is out of range";
    return;
  }
  if (const int rc = pthread_getschedparam(pthread_self(), &old_policy_, &old_param_); rc != 0) {
    error_ = std::string("pthread_getschedparam: ") + std::strerror(rc);
    return;
  }
  sched_param param{};
  param.sched_priority = priority;
  if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); rc != 0) {
    error_ = std::string("SCHED_FIFO refused (needs CAP_SYS_NICE): ") + std::strerror(rc);
    return;
  }
  active_ = true;
}

ScopedRealtimePriority::~ScopedRealtimePriority() {
  if (active_) pthread_setschedparam(pthread_self(), old_policy_, &old_param_);
}

PriorityInheritanceMutex::PriorityInheritanceMutex() {
  pthread_mutexattr_t attr;
  pthread_mutexattr_init(&attr);
  const int rc = pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_INHERIT);
  const int rc2 = rc == 0 ? pthread_mutex_init(&mutex_, &attr) : rc;
  pthread_mutexattr_destroy(&attr);
  if (rc2 != 0) throw std::system_error(rc2, std::generic_category(), "PriorityInheritanceMutex");
}

PriorityInheritanceMutex::~PriorityInheritanceMutex() { pthread_mutex_destroy(&mutex_); }

void PriorityInheritanceMutex::lock() {
  if (const int rc = pthread_mutex_lock(&mutex_); rc != 0)
    throw std::system_error(rc, std::generic_category(), "PriorityInheritanceMutex::lock");
}

bool PriorityInheritanceMutex::try_lock() { return pthread_mutex_trylock(&mutex_) == 0; }

void PriorityInheritanceMutex::unlock() { pthread_mutex_unlock(&mutex_); }

}  // namespace pivot::mesh
