// Rauch-Tung-Striebel smoothing of InsFilter's error state (pure: no I/O, no clock, no heap;
// docs/estimator.md, "Smoother").
//
// The forward filter hands out one SmootherNode per filter step that changed its state by a measurement
// (every GNSS epoch, magnetometer, barometer, still or NHC update), plus one where it starts (alignment or
// Initialize). A node holds what the backward pass needs of that step:
//   phi      the error-state transition from the previous node's a-posteriori state to this node's a-priori
//            state: the product of the (I + F dt) of every covariance prediction in between (the same F as
//            the covariance prediction, so P_prior = phi P_post(prev) phi^T + Q exactly in the filter's
//            terms);
//   p_prior  P before this node's updates, p_post after them;
//   dx       the error state injected into the nominal state by this node's updates (the filter resets its
//            error state to zero after each update, so the a-posteriori estimate is the nominal state
//            itself);
//   linked   false where the chain is cut: the first node, a covariance reset, a position or heading reset by
//            a recovery rule, a capped variance (the relation P_prior = phi P_post phi^T + Q no longer
//            holds).
// The backward pass runs over nodes newest first, holding two of them at a time (RtsStep): a caller keeps the
// nodes wherever it likes (tnav ins: a scratch file, so memory does not grow with the file's length).
//
// Smoothed error ds_k (the correction still to apply to node k's a-posteriori nominal state, conventions of
// ins_filter.hpp: p_true = p_est + dp, q_true = exp(phi) q_est, b_true = b_est + db), with the next node k+1:
//   C_k  = P_post(k) phi(k+1)^T P_prior(k+1)^-1
//   ds_k = C_k (ds_{k+1} + dx_{k+1})                 (ds_{k+1} + dx_{k+1}: node k+1's error w.r.t. its prior)
//   Ps_k = P_post(k) + C_k (Ps_{k+1} - P_prior(k+1)) C_k^T
// and at the newest node of a chain (or before a cut) ds = 0, Ps = P_post: the forward estimate.
// Between nodes the nominal state is continuous (nothing was injected); a caller interpolates the correction
// linearly from ds_k (just after node k) to ds_{k+1} + dx_{k+1} (just before node k+1): CorrectionAt.
#pragma once

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdint>

#include "math/rotation.hpp"

namespace tn::math::ins {

template <typename T, int S>
struct SmootherNode {
  uint64_t t_us = 0;
  bool linked = false;
  Eigen::Matrix<T, S, S> phi = Eigen::Matrix<T, S, S>::Identity();
  Eigen::Matrix<T, S, S> p_prior = Eigen::Matrix<T, S, S>::Zero();
  Eigen::Matrix<T, S, S> p_post = Eigen::Matrix<T, S, S>::Zero();
  Eigen::Matrix<T, S, 1> dx = Eigen::Matrix<T, S, 1>::Zero();
};

/// What InsFilter fills while a node is being built, and where it hands each finished node (a plain function
/// pointer and context: no allocation, no virtual call). Attach with InsFilter::SetSmootherTap.
template <typename T, int S>
struct SmootherTap {
  using Sink = void (*)(void* ctx, const SmootherNode<T, S>& node);
  Sink sink = nullptr;
  void* ctx = nullptr;
  SmootherNode<T, S> node;  // the node being built (phi accumulates between nodes)
  bool open = false;        // this step changed the state: p_prior is taken, dx accumulates
  bool chained = false;     // a node was emitted since the start: phi means something
  bool cut = false;         // something since the last node breaks the chain
  uint32_t nodes = 0;
};

/// The smoothed error at one node and its covariance.
template <typename T, int S>
struct SmoothedNode {
  uint64_t t_us = 0;
  bool linked = false;  // the node's `linked`: interpolation from the previous node applies
  Eigen::Matrix<T, S, 1> ds = Eigen::Matrix<T, S, 1>::Zero();        // correction after the node's updates
  Eigen::Matrix<T, S, 1> ds_prior = Eigen::Matrix<T, S, 1>::Zero();  // ds + dx: w.r.t. the state before them
  Eigen::Matrix<T, S, S> ps = Eigen::Matrix<T, S, S>::Zero();
};

/// What the rows between nodes need of a smoothed node (CorrectionAt, VarianceAt): its corrections and
/// variances, without the full covariance (a tenth of its size for a caller that keeps them on disk).
template <typename T, int S>
struct SmoothedPoint {
  uint64_t t_us = 0;
  bool linked = false;
  Eigen::Matrix<T, S, 1> ds = Eigen::Matrix<T, S, 1>::Zero();
  Eigen::Matrix<T, S, 1> ds_prior = Eigen::Matrix<T, S, 1>::Zero();
  Eigen::Matrix<T, S, 1> var = Eigen::Matrix<T, S, 1>::Zero();  // diagonal of ps
};

template <typename T, int S>
SmoothedPoint<T, S> PointOf(const SmoothedNode<T, S>& n) {
  SmoothedPoint<T, S> p;
  p.t_us = n.t_us;
  p.linked = n.linked;
  p.ds = n.ds;
  p.ds_prior = n.ds_prior;
  p.var = n.ps.diagonal();
  return p;
}

/// The end of a chain (the newest node, or the last one before a cut): the forward estimate.
template <typename T, int S>
SmoothedNode<T, S> RtsEnd(const SmootherNode<T, S>& k) {
  SmoothedNode<T, S> out;
  out.t_us = k.t_us;
  out.linked = k.linked;
  out.ds_prior = k.dx;
  out.ps = k.p_post;
  return out;
}

/// One backward step from node k+1 (already smoothed: next, s_next) to node k. Returns false, with *out the
/// chain end RtsEnd(k), when next is not linked to k or P_prior(k+1) is not positive definite (a cut).
template <typename T, int S>
bool RtsStep(const SmootherNode<T, S>& k, const SmootherNode<T, S>& next, const SmoothedNode<T, S>& s_next,
             SmoothedNode<T, S>* out) {
  *out = RtsEnd(k);
  if (!next.linked) return false;
  using Mat = Eigen::Matrix<T, S, S>;
  using Vec = Eigen::Matrix<T, S, 1>;
  // C^T = P_prior^-1 phi P_post (P_prior symmetric), solved on the correlation form D P_prior D with
  // D = diag(P_prior)^-1/2: the variances span 24 orders of magnitude (an unknown position at 1e12 m^2 beside
  // a bias at 1e-12 (rad/s)^2), their correlations do not.
  const Vec pd = next.p_prior.diagonal();
  if (!(pd.minCoeff() > T(0)) || !pd.allFinite()) return false;
  const Vec d = pd.cwiseSqrt().cwiseInverse();
  const Mat pn = d.asDiagonal() * next.p_prior * d.asDiagonal();
  const Eigen::LLT<Mat> llt(pn);
  if (llt.info() != Eigen::Success) return false;
  const Mat ct = d.asDiagonal() * llt.solve(d.asDiagonal() * (next.phi * k.p_post));
  const Mat c = ct.transpose();
  const Eigen::Matrix<T, S, 1> ds = c * s_next.ds_prior;
  Mat ps = k.p_post + c * (s_next.ps - next.p_prior) * ct;
  ps = T(0.5) * (ps + ps.transpose());
  if (!ds.allFinite() || !ps.allFinite()) return false;
  out->ds = ds;
  out->ds_prior = ds + k.dx;
  out->ps = ps;
  return true;
}

/// The correction at time t_us between two smoothed nodes a (older) and b (newer) of one chain: linear from
/// a.ds to b.ds_prior. Before a, after b, or when b is null or starts a new chain (not linked): a.ds held.
template <typename T, int S>
Eigen::Matrix<T, S, 1> CorrectionAt(uint64_t t_us, const SmoothedPoint<T, S>& a,
                                    const SmoothedPoint<T, S>* b) {
  if (b == nullptr || !b->linked || t_us <= a.t_us || b->t_us <= a.t_us) return a.ds;
  if (t_us >= b->t_us) return b->ds;
  const T w = static_cast<T>(static_cast<double>(t_us - a.t_us) / static_cast<double>(b->t_us - a.t_us));
  return a.ds + w * (b->ds_prior - a.ds);
}

/// The variances at t_us, interpolated as CorrectionAt (from a.var to b.var). Inside a long gap between nodes
/// (an outage) this understates the smoothed uncertainty, which peaks between them (docs/estimator.md).
template <typename T, int S>
Eigen::Matrix<T, S, 1> VarianceAt(uint64_t t_us, const SmoothedPoint<T, S>& a, const SmoothedPoint<T, S>* b) {
  if (b == nullptr || !b->linked || t_us <= a.t_us || b->t_us <= a.t_us) return a.var;
  if (t_us >= b->t_us) return b->var;
  const T w = static_cast<T>(static_cast<double>(t_us - a.t_us) / static_cast<double>(b->t_us - a.t_us));
  return a.var + w * (b->var - a.var);
}

}  // namespace tn::math::ins
