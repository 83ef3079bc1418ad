#pragma once
// libgpiod (1.6 API) backends of GpioInput and GpioOutput on the GPIO character device.
// Chips are found by path (/dev/gpiochip0), name (gpiochip0), label (tegra234-gpio,
// 9030000.pl061) or number; lines by offset or by name. An input requests both-edge events:
// a thread waits on the line's event descriptor, debounces in software and hands the edges
// (kernel timestamps, CLOCK_MONOTONIC) to a lock-free ring and to the edge hook.
// Debounce is asymmetric on purpose: the first edge of a burst is reported at once (an e-stop
// press must not wait), later edges within `debounce` of it are swallowed and counted, and the
// settled level is reported when the burst ends.
#include <atomic>
#include <cstdint>
#include <thread>

#include "strider/core/arena.hpp"
#include "strider/core/spsc_ring.hpp"
#include "strider/hal/gpio.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace strider::hal::linux_backend {

struct GpiodLineConfig {
  const char* chip = "gpiochip0";  // path, name, label or number
  const char* line_name = "";      // when set, used instead of the offset
  unsigned offset = 0;
  bool active_low = false;
  const char* consumer = "strider";
  int rt_priority = 0;  // inputs: SCHED_FIFO priority of the edge thread (0: normal scheduling)
};

struct GpiodInputCounters {
  std::uint64_t edges = 0;        // accepted (debounced) edges
  std::uint64_t bounces = 0;      // swallowed within the debounce time
  std::uint64_t ring_full = 0;    // accepted but the ring was full
  std::uint64_t read_errors = 0;  // level or event reads that failed
};

class GpiodInput final : public GpioInput {
 public:
  GpiodInput() = default;
  GpiodInput(const GpiodInput&) = delete;
  GpiodInput& operator=(const GpiodInput&) = delete;
  ~GpiodInput() override { close(); }

  // Opens the chip, requests the line for both-edge events and starts the event thread. The
  // error names what failed (chip not found, line busy, ...).
  [[nodiscard]] core::Status open(core::Arena& arena, const GpiodLineConfig& config,
                                  core::TimeNs debounce, std::size_t edge_capacity);
  void close();

  [[nodiscard]] core::Status read_level(bool& active) override;
  [[nodiscard]] core::Status read_edge(GpioEdge& edge) override;
  [[nodiscard]] core::Status set_edge_hook(EdgeHook hook, void* context) override;
  [[nodiscard]] GpiodInputCounters counters() const;
  // Whether the edge thread got the SCHED_FIFO priority asked for (it needs CAP_SYS_NICE).
  [[nodiscard]] bool realtime() const { return realtime_; }

 private:
  void event_loop();
  void accept(const GpioEdge& e);

  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
  core::TimeNs debounce_ = 0;
  core::SpscRing<GpioEdge> ring_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> failed_{false};
  std::atomic<EdgeHook> hook_{nullptr};
  std::atomic<void*> hook_context_{nullptr};
  bool realtime_ = false;
  bool level_ = false;               // debounced level (event thread)
  core::TimeNs last_accepted_ = -1;  // event thread
  std::atomic<std::uint64_t> edges_{0}, bounces_{0}, ring_full_{0}, read_errors_{0};
};

class GpiodOutput final : public GpioOutput {
 public:
  GpiodOutput() = default;
  GpiodOutput(const GpiodOutput&) = delete;
  GpiodOutput& operator=(const GpiodOutput&) = delete;
  ~GpiodOutput() override { close(); }

  [[nodiscard]] core::Status open(const GpiodLineConfig& config, bool initial);
  void close();
  [[nodiscard]] core::Status write(bool active) override;
  [[nodiscard]] bool last_written() const override { return last_; }
  // The line's value as the kernel reports it (read back through the same request).
  [[nodiscard]] core::Status read_back(bool& active) const;

 private:
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
  bool last_ = false;
};

}  // namespace strider::hal::linux_backend
