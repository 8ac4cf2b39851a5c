# The World Magnetic Models built into the program (rig/data/WMM*.COF, oldest first), written
# into a generated source that defines rig::env::embedded_wmm_cofs(). One definition for every
# library that carries them (riglib, the fuzz targets' parser library).
function(rig_generate_embedded_wmm output)
  file(READ ${PROJECT_SOURCE_DIR}/rig/data/WMM2015v2.COF RIG_WMM2015_TEXT)
  file(READ ${PROJECT_SOURCE_DIR}/rig/data/WMM2020.COF RIG_WMM2020_TEXT)
  file(READ ${PROJECT_SOURCE_DIR}/rig/data/WMM2025.COF RIG_WMM2025_TEXT)
  configure_file(${PROJECT_SOURCE_DIR}/rig/env/embedded_wmm.cpp.in ${output} @ONLY)
endfunction()
