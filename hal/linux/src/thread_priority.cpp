#include "strider/hal/linux/thread_priority.hpp"

#include <pthread.h>
#include <sched.h>

namespace strider::hal::linux_backend {

bool set_fifo(std::thread& t, int priority) {
  if (priority <= 0) return false;
  sched_param sp{};
  sp.sched_priority = priority;
  return pthread_setschedparam(t.native_handle(), SCHED_FIFO, &sp) == 0;
}

bool set_fifo_self(int priority) {
  if (priority <= 0) return false;
  sched_param sp{};
  sp.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
}

}  // namespace strider::hal::linux_backend
