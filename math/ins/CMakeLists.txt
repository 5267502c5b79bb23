# Navigation estimator (error-state GNSS/INS filter): pure, no I/O, no clock, no heap. Builds for host and target.
tn_add_pure_library(tn_ins ${CMAKE_CURRENT_SOURCE_DIR} DEPS tn_math)
