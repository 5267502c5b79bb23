// All of InsFilter's member definitions, one file per job (docs/architecture.md, "The estimator's files").
// Included only by the explicit instantiation files ins_filter_float.cpp, ins_filter_double.cpp,
// ins_filter_scale.cpp and ins_filter_air.cpp.
#pragma once

#include "math/ins/ins_airspeed_fusion_impl.hpp"
#include "math/ins/ins_alignment_impl.hpp"
#include "math/ins/ins_array_fusion_impl.hpp"
#include "math/ins/ins_baro_fusion_impl.hpp"
#include "math/ins/ins_filter.hpp"
#include "math/ins/ins_filter_core_impl.hpp"
#include "math/ins/ins_gnss_fusion_impl.hpp"
#include "math/ins/ins_mag_fusion_impl.hpp"
#include "math/ins/ins_nhc_fusion_impl.hpp"
#include "math/ins/ins_prediction_impl.hpp"
#include "math/ins/ins_recovery_impl.hpp"
#include "math/ins/ins_scale_states_impl.hpp"
#include "math/ins/ins_smoother_tap_impl.hpp"
#include "math/ins/ins_still_fusion_impl.hpp"
#include "math/ins/ins_update_impl.hpp"
