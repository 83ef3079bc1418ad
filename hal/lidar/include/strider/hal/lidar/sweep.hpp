#pragma once
// Cuts a stream of lidar returns into revolutions at a configured azimuth (0 = the wrap).
//
// Each return's azimuth is taken relative to the cut. A sweep ends where that relative azimuth
// falls back by more than half a turn, so a wrap inside a packet splits the packet, and lost
// packets near the cut do not merge two revolutions. A return that arrives from just before the
// cut after the sweep has already closed (a packet reordered across the wrap) is late: it is
// dropped and counted, never folded into the next revolution.
#include <cstdint>

namespace strider::hal::lidar {

class SweepAssembler {
 public:
  enum class Place : std::uint8_t { kCurrent, kNext, kLate };

  explicit SweepAssembler(std::uint16_t cut_centideg = 0, std::uint16_t late_window = 3000)
      : cut_(cut_centideg % 36000), window_(late_window) {}

  // Where a return at `azimuth` (0.01 deg, the wire's direction of rotation) belongs.
  [[nodiscard]] Place place(std::uint16_t azimuth) {
    const int rel = (static_cast<int>(azimuth) - cut_ + 36000) % 36000;
    if (!started_) {
      started_ = true;
      last_ = rel;
      return Place::kCurrent;
    }
    if (rel < last_ && last_ - rel > 18000) {
      last_ = rel;
      ++sweeps_;
      return Place::kNext;
    }
    if (rel > last_ && last_ < window_ && rel > 36000 - window_) {
      ++late_;
      return Place::kLate;
    }
    if (rel > last_) last_ = rel;  // a return reordered inside the sweep keeps the maximum
    return Place::kCurrent;
  }
  void reset() { started_ = false; }
  [[nodiscard]] std::uint64_t sweeps() const { return sweeps_; }
  [[nodiscard]] std::uint64_t late() const { return late_; }

 private:
  int cut_;
  int window_;
  int last_ = 0;
  bool started_ = false;
  std::uint64_t sweeps_ = 0;
  std::uint64_t late_ = 0;
};

}  // namespace strider::hal::lidar
