// The smoother tap (double instantiations only): the node emitted by filter steps that changed the
// state (ins_smoother.hpp).
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

// Take P before the first change of this step's node.
template <typename T, int N, int S>
inline void InsFilter<T, N, S>::TapOpen() {
  if constexpr (kWithTap) {
    if (this->smoother_tap != nullptr && !this->smoother_tap->open) {
      this->smoother_tap->open = true;
      this->smoother_tap->node.p_prior = P_;
    }
  }
}

// Mark a cut in the chain (a reset: the node is not linked to the one before).
template <typename T, int N, int S>
inline void InsFilter<T, N, S>::TapCut() {
  if constexpr (kWithTap) {
    TapOpen();
    if (this->smoother_tap != nullptr) this->smoother_tap->cut = true;
  }
}

// Emit the open node (if any) at t_us.
template <typename T, int N, int S>
inline void InsFilter<T, N, S>::TapEmit(uint64_t t_us) {
  if constexpr (kWithTap) {
    if (this->smoother_tap != nullptr && this->smoother_tap->open) TapEmitNode(t_us);
  } else {
    (void)t_us;
  }
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::TapEmitNode(uint64_t t_us) {
  static_assert(W, "smoother tap: double only");
  SmootherTap<T, S>* tap = this->smoother_tap;
  tap->node.t_us = t_us;
  tap->node.linked = tap->chained && !tap->cut;
  tap->node.p_post = P_;
  if (tap->sink != nullptr) tap->sink(tap->ctx, tap->node);
  ++tap->nodes;
  tap->node.phi.setIdentity();
  tap->node.dx.setZero();
  tap->open = false;
  tap->cut = false;
  tap->chained = true;
}

}  // namespace tn::math::ins
