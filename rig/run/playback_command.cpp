#include "rig/run/playback_command.h"

#include "rig/run/rig_backend.h"

namespace rig::run {

io::TableCommand playback_command(const scenario::PlaybackStep& step) {
  io::GroundMotionCsvOptions csv;
  csv.accel_column = step.column;
  csv.unit = step.unit == "g" ? io::AccelUnit::kG : io::AccelUnit::kMetresPerSecond2;
  auto record = io::read_ground_motion(step.file, csv);
  if (!record) throw RigError(record.error().to_string());
  io::TableCommandSettings cs;
  cs.stroke_m = step.scale_to_stroke_m;
  cs.highpass_hz = step.highpass_hz;
  cs.duration_s = step.duration_s;
  auto command = io::to_table_command(record.value(), cs);
  if (!command) throw RigError(command.error().to_string());
  return std::move(command.value());
}

}  // namespace rig::run
