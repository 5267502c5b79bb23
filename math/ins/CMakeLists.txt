# Navigation estimator (error-state GNSS/INS filter): pure, no I/O, no clock, no heap. Builds for host and target.
# The member definitions are one header per job (*_impl.hpp, gathered by ins_filter_impl.hpp); these three files
# instantiate them explicitly (docs/architecture.md, "The estimator's files").
tn_add_pure_library(tn_ins ${CMAKE_CURRENT_SOURCE_DIR} SOURCES
  ins_filter_float.cpp ins_filter_double.cpp ins_filter_scale.cpp ins_filter_air.cpp
  DEPS tn_math)
