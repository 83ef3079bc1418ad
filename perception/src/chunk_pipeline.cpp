#include "strider/perception/chunk_pipeline.hpp"

namespace strider::perception {

bool CameraStairMerge::drain(StructureMap& map, core::TimeNs now) {
  if (detections == nullptr) return false;
  bool changed = false;
  Stairs s;
  while (detections->try_pop(s)) {
    const std::size_t before = map.stair_count();
    if (map.merge(s, kSeenByCamera, now) < 0) {
      ++list_full;
      continue;
    }
    ++merged;
    if (map.stair_count() > before) ++new_stairs;
    changed = true;
  }
  return changed;
}

ChunkPipeline::Step ChunkPipeline::step(core::TimeNs now) {
  Step out;
  if (p_.history->size() == 0) return out;
  out.have_pose = true;
  const core::Pose2 p = p_.history->at(p_.history->newest_stamp());
  StreamMap& stream = *p_.stream;
  // Chunks the robot has left behind that wait to be built, plus the one in hand: the
  // planner's back-pressure input.
  out.queued = stream.chunker().due(p.x, p.y) +
               (stream.chunk_in_progress() || stage_ != Stage::kChunking ? 1 : 0);
  out.changed = p_.structures != nullptr && camera_.drain(*p_.structures, now);
  const core::TimeNs t0 = p_.cpu_clock != nullptr ? p_.cpu_clock->now() : 0;
  auto took = [&] { return p_.cpu_clock != nullptr ? p_.cpu_clock->now() - t0 : 0; };
  switch (stage_) {
    case Stage::kDetect:
      p_.detector->build_histograms(stream.rolling());
      p_.detector->detect();
      p_.structures->update(*p_.detector, now);
      {
        const RollingGrid& g = stream.rolling();
        (void)p_.structures->refute_camera_only(g.box(0, g.nx(), 0, g.ny()), 1.0);
      }
      out.changed = true;
      p_.labeler->enqueue(*p_.structures, stream.static_grid());
      ++detections_;
      current_.detect_ns = took();
      stage_ = Stage::kLabel;
      return out;
    case Stage::kLabel: {
      // As many cycles as the regions need, each looking at a bounded number of points.
      const bool done = p_.labeler->step(stream, stream.params().chunk_step.max_refill_points);
      current_.label_ns += took();
      if (!done) return out;
      timings_[timing_count_++ % kTimings] = current_;
      stage_ = Stage::kChunking;
      return out;
    }
    case Stage::kChunking:
      break;
  }
  // A completed chunk is read from the stream (last_chunk) and handed to the detector.
  const bool was_building = stream.chunk_in_progress();
  const bool done = stream.update(p.x, p.y, now);
  if (!was_building && (done || stream.chunk_in_progress())) current_ = ChunkTiming{};
  if (was_building || done || stream.chunk_in_progress()) current_.build_ns += took();
  if (done && p_.detector != nullptr) {
    current_.fits = stream.last_chunk().fits;
    stage_ = Stage::kDetect;
  }
  return out;
}

}  // namespace strider::perception
