# Navigation estimator (error-state GNSS/INS filter): pure, no I/O, no clock, no heap. Builds for host and target.
# The member definitions are one header per job (*_impl.hpp, gathered by ins_filter_impl.hpp); these three files
# instantiate them explicitly (docs/architecture.md, "The estimator's files"). The target presets compile only
# the float builds the unit and the bench image use (16-state and air-data); the double builds and the
# scale-factor build serve the host tools and tests only (not compiling them on the target saves CI time;
# the images are the same, link-time optimisation dropped them).
tn_add_pure_library(tn_ins ${CMAKE_CURRENT_SOURCE_DIR} SOURCES ins_filter_float.cpp ins_filter_air.cpp DEPS tn_math)
if(NOT TETRANAV_IS_TARGET)
  target_sources(tn_ins PRIVATE ins_filter_double.cpp ins_filter_air_double.cpp ins_filter_scale.cpp)
endif()
