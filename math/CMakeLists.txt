# Pure navigation math: no I/O, no clock, no heap. Builds for host and target.
# math/ins/ is its own library (tn_ins, math/ins/CMakeLists.txt).
tn_add_pure_library(tn_math ${CMAKE_CURRENT_SOURCE_DIR} SOURCES
  accel_array.cpp array_filter.cpp air_data.cpp air_data_sensor.cpp atmosphere.cpp compass.cpp geodesy.cpp
  humidity.cpp imu6.cpp magnetic_model.cpp strapdown.cpp vertical_speed.cpp)
# -Os on the board for the models of the slower sensors (air data 25 Hz, the WMM once a second at most); the
# 200 Hz path (accel_array, imu6, strapdown, geodesy) keeps -O2, and compass.cpp too: it defines out-of-line
# Vector3 norms that the 200 Hz code calls (toolchain/check_size_optimized.py).
tn_size_optimized(tn_math air_data.cpp air_data_sensor.cpp atmosphere.cpp humidity.cpp magnetic_model.cpp
  vertical_speed.cpp)
add_subdirectory(ins)

# Magnetic model coefficient tables, generated at build time from the published files in math/data/ (the .COF
# and .SHC files are the single source of truth; see math/data/README.md).
set(tn_mag_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${tn_mag_gen_dir}/wmm2025_coefficients.inc ${tn_mag_gen_dir}/igrf14_coefficients.inc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${tn_mag_gen_dir}
  COMMAND ${CMAKE_COMMAND} -DWMM_COF=${CMAKE_CURRENT_SOURCE_DIR}/data/WMM2025.COF -DWMM_COF_NAME=WMM2025.COF
          -DWMM_OUT=${tn_mag_gen_dir}/wmm2025_coefficients.inc
          -DIGRF_SHC=${CMAKE_CURRENT_SOURCE_DIR}/data/IGRF14.SHC -DIGRF_SHC_NAME=IGRF14.SHC
          -DIGRF_OUT=${tn_mag_gen_dir}/igrf14_coefficients.inc
          -P ${CMAKE_CURRENT_SOURCE_DIR}/data/generate_magnetic_tables.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/WMM2025.COF ${CMAKE_CURRENT_SOURCE_DIR}/data/IGRF14.SHC
          ${CMAKE_CURRENT_SOURCE_DIR}/data/generate_magnetic_tables.cmake
  COMMENT "Generating magnetic model coefficient tables from WMM2025.COF and IGRF14.SHC"
  VERBATIM)
target_sources(tn_math PRIVATE ${tn_mag_gen_dir}/wmm2025_coefficients.inc ${tn_mag_gen_dir}/igrf14_coefficients.inc)
target_include_directories(tn_math PRIVATE ${tn_mag_gen_dir})
