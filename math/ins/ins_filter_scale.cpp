// The scale-factor instantiations of the error-state filter (InsFilter<T, N, kNumStatesScale>): the same
// definitions as ins_filter.cpp, instantiated in a translation unit of their own (see the end of that file).
#define TN_INS_FILTER_SCALE_TU
#include "math/ins/ins_filter.cpp"  // NOLINT(bugprone-suspicious-include): one set of definitions
