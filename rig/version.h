#pragma once
namespace rig {
/// The software version written into every run record.
const char* software_version();
}  // namespace rig
