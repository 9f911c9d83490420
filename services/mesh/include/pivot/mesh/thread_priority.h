#pragma once
// Real-time scheduling for a thread and for the threads it starts.
//
// Linux threads start with their creator's policy and priority (glibc's default
// PTHREAD_INHERIT_SCHED). So a Node created inside a ScopedRealtimePriority gets its Fast DDS
// threads (receive, events) at that priority, and the creating thread goes back to what it
// was when the scope ends. Needs CAP_SYS_NICE (or an RLIMIT_RTPRIO allowance); without it
// nothing changes and active() says so.

#include <pthread.h>
#include <sched.h>

#include <string>

namespace pivot::mesh {

/// The project's SCHED_FIFO priorities, kept together so their order is visible:
/// - the replayer's publishing thread, which stands in for a robot's I/O and keeps a schedule;
/// - the robot gateway and the 200 Hz control loop when run real-time (the faults suite starts
///   them under `chrt --fifo` with this priority);
/// - a recorder's DDS receive threads: above every normal thread, so a message is stamped when
///   it arrives, not when a busy CPU gets round to it, but below the control loop, which a
///   recorder on the robot's host must never delay.
inline constexpr int kReplayPublishPriority = 20;
inline constexpr int kControlLoopPriority = 10;
inline constexpr int kRecordReceivePriority = 5;

class ScopedRealtimePriority {
 public:
  /// Switches the calling thread to SCHED_FIFO `priority` (1..99). With `enabled` false it
  /// changes nothing and reports no error (a caller's "real-time off" option).
  explicit ScopedRealtimePriority(int priority, bool enabled = true);
  /// Restores the calling thread's previous policy and priority (if it was changed).
  ~ScopedRealtimePriority();
  ScopedRealtimePriority(const ScopedRealtimePriority&) = delete;
  ScopedRealtimePriority& operator=(const ScopedRealtimePriority&) = delete;

  /// True while the thread runs SCHED_FIFO because of this object.
  bool active() const { return active_; }
  /// Why the switch was refused (empty when active or not enabled).
  const std::string& error() const { return error_; }

 private:
  bool active_ = false;
  int old_policy_ = SCHED_OTHER;
  sched_param old_param_{};
  std::string error_;
};

/// A mutex with priority inheritance (PTHREAD_PRIO_INHERIT), for a lock that a real-time
/// thread shares with normal ones: while a real-time thread waits for it, the holder runs at
/// the waiter's priority, so a holder preempted by other normal work cannot hold the
/// real-time thread for scheduler time slices, as a std::mutex can. Lockable, for
/// std::lock_guard / std::unique_lock.
class PriorityInheritanceMutex {
 public:
  PriorityInheritanceMutex();
  ~PriorityInheritanceMutex();
  PriorityInheritanceMutex(const PriorityInheritanceMutex&) = delete;
  PriorityInheritanceMutex& operator=(const PriorityInheritanceMutex&) = delete;

  void lock();
  bool try_lock();
  void unlock();

 private:
  pthread_mutex_t mutex_;
};

}  // namespace pivot::mesh
