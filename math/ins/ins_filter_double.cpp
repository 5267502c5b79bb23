// The 16-state double instantiation of the error-state filter (InsFilter<double>, with the smoother tap): the
// same definitions as ins_filter.cpp, instantiated in a translation unit of their own (see the end of that file).
#define TN_INS_FILTER_DOUBLE_TU
#include "math/ins/ins_filter.cpp"  // NOLINT(bugprone-suspicious-include): one set of definitions
