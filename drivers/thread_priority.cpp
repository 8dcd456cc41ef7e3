#include "drivers/thread_priority.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace emalive::drivers {

std::string setCurrentThreadRealtime(int priority) {
  if (priority <= 0) return {};
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  return rc == 0 ? std::string() : std::string("SCHED_FIFO ") + std::to_string(priority) + ": " + std::strerror(rc);
}

}  // namespace emalive::drivers
