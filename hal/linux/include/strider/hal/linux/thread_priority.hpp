#pragma once
// Real-time priority for a Linux backend's own I/O thread (CAN receive, GPIO edges).
#include <thread>

namespace strider::hal::linux_backend {

// SCHED_FIFO at `priority`; false when not asked (0) or not permitted (needs CAP_SYS_NICE).
bool set_fifo(std::thread& t, int priority);
// The calling thread: SCHED_FIFO at `priority`; false when refused.
bool set_fifo_self(int priority);

}  // namespace strider::hal::linux_backend
