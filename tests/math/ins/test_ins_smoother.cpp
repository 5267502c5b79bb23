// math/ins Rauch-Tung-Striebel smoother (ins_smoother.hpp): against a batch least-squares solution of the
// same linear-Gaussian problem (the independent oracle: the smoother is that solution computed recursively),
// and on the error-state filter over generated drives with known truth (tests/math/ins/ins_test_sim.hpp).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "math/ins/ins_filter.hpp"
#include "math/ins/ins_smoother.hpp"
#include "tests/math/ins/ins_test_sim.hpp"

namespace {

using namespace tn::test::ins;
namespace mi = tn::math::ins;

constexpr int kS = mi::kNumStates;
using Mat = Eigen::Matrix<double, kS, kS>;
using Vec = Eigen::Matrix<double, kS, 1>;
using Node = mi::SmootherNode<double, kS>;
using Smoothed = mi::SmoothedNode<double, kS>;

// The backward pass over nodes held in memory (tnav ins holds them in a scratch file): newest first.
std::vector<Smoothed> Backward(const std::vector<Node>& nodes, int* cuts) {
  std::vector<Smoothed> s(nodes.size());
  *cuts = 0;
  if (nodes.empty()) return s;
  s.back() = mi::RtsEnd(nodes.back());
  for (size_t i = nodes.size() - 1; i-- > 0;) {
    if (!mi::RtsStep(nodes[i], nodes[i + 1], s[i + 1], &s[i])) ++*cuts;
  }
  return s;
}

// GIVEN a linear-Gaussian system x_k = Phi_k x_{k-1} + w (16 states), a prior on x_0 and 6 noisy linear
// measurements per epoch, filtered in error-state form (the estimate is the nominal state, every update
// injected into it, as InsFilter does)
// THEN the smoothed states and variances equal the batch least-squares solution over all epochs at once
// (normal equations of the whole trajectory, solved densely) to rounding.
TEST(InsSmoother, RtsEqualsBatchLeastSquares) {
  const int epochs = 24, m = 6;
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Mat p0 = Vec::Constant(4.0).asDiagonal();
  Vec q_diag;
  for (int i = 0; i < kS; ++i) q_diag(i) = 0.01 + 0.1 * u01(rng);
  const Mat q = q_diag.asDiagonal();
  Eigen::Matrix<double, m, kS> h;
  for (int r = 0; r < m; ++r) {
    for (int c = 0; c < kS; ++c) h(r, c) = n01(rng);
  }
  const Eigen::Matrix<double, m, m> rm = Eigen::Matrix<double, m, 1>::Constant(0.5).asDiagonal();
  std::vector<Mat> phis(epochs + 1, Mat::Identity());
  std::vector<Eigen::Matrix<double, m, 1>> zs(epochs + 1);
  // Truth and measurements.
  Vec x = Vec::Zero();
  for (int i = 0; i < kS; ++i) x(i) = 2.0 * n01(rng);
  for (int k = 1; k <= epochs; ++k) {
    for (int r = 0; r < kS; ++r) {
      for (int c = 0; c < kS; ++c) phis[k](r, c) += 0.08 * n01(rng);
    }
    Vec w;
    for (int i = 0; i < kS; ++i) w(i) = std::sqrt(q_diag(i)) * n01(rng);
    x = phis[k] * x + w;
    zs[k] = h * x;
    for (int r = 0; r < m; ++r) zs[k](r) += std::sqrt(rm(r, r)) * n01(rng);
  }
  // Forward filter in error-state form.
  std::vector<Node> nodes(epochs + 1);
  std::vector<Vec> nominal(epochs + 1);
  Vec xn = Vec::Zero();
  Mat p = p0;
  nodes[0].p_prior = nodes[0].p_post = p0;
  nominal[0] = xn;
  for (int k = 1; k <= epochs; ++k) {
    xn = phis[k] * xn;
    p = phis[k] * p * phis[k].transpose() + q;
    Node& n = nodes[static_cast<size_t>(k)];
    n.t_us = static_cast<uint64_t>(k) * 1000;
    n.linked = true;
    n.phi = phis[k];
    n.p_prior = p;
    const Eigen::Matrix<double, m, m> s = h * p * h.transpose() + rm;
    const Eigen::Matrix<double, kS, m> kg = p * h.transpose() * s.inverse();
    const Vec dx = kg * (zs[k] - h * xn);
    const Mat ikh = Mat::Identity() - kg * h;
    p = ikh * p * ikh.transpose() + kg * rm * kg.transpose();
    xn += dx;
    n.dx = dx;
    n.p_post = p;
    nominal[static_cast<size_t>(k)] = xn;
  }
  int cuts = 0;
  const std::vector<Smoothed> sm = Backward(nodes, &cuts);
  EXPECT_EQ(cuts, 0);
  // Batch: minimise |x0|^2_P0^-1 + sum |x_k - Phi_k x_{k-1}|^2_Q^-1 + sum |z_k - H x_k|^2_R^-1.
  const int n_all = (epochs + 1) * kS;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n_all, n_all);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n_all);
  a.block(0, 0, kS, kS) += p0.inverse();
  const Mat qi = q.inverse();
  const Eigen::Matrix<double, m, m> ri = rm.inverse();
  for (int k = 1; k <= epochs; ++k) {
    const int ik = k * kS, ip = (k - 1) * kS;
    a.block(ik, ik, kS, kS) += qi + h.transpose() * ri * h;
    a.block(ip, ip, kS, kS) += phis[k].transpose() * qi * phis[k];
    a.block(ik, ip, kS, kS) -= qi * phis[k];
    a.block(ip, ik, kS, kS) -= phis[k].transpose() * qi;
    b.segment(ik, kS) += h.transpose() * ri * zs[k];
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(a);
  ASSERT_EQ(llt.info(), Eigen::Success);
  const Eigen::VectorXd xb = llt.solve(b);
  const Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(n_all, n_all));
  double worst_x = 0, worst_p = 0;
  for (int k = 0; k <= epochs; ++k) {
    const Vec xs = nominal[static_cast<size_t>(k)] + sm[static_cast<size_t>(k)].ds;
    worst_x = std::max(worst_x, (xs - xb.segment(k * kS, kS)).cwiseAbs().maxCoeff());
    const Vec pd = cov.block(k * kS, k * kS, kS, kS).diagonal();
    worst_p = std::max(
        worst_p, ((sm[static_cast<size_t>(k)].ps.diagonal() - pd).cwiseQuotient(pd)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_x, 1e-8);
  EXPECT_LT(worst_p, 1e-8);
  // And it is not the forward filter: the first epochs move by far more than that.
  EXPECT_GT((xb.segment(kS, kS) - nominal[1]).cwiseAbs().maxCoeff(), 1e-2);
}

// GIVEN a chain cut at a node (not linked) THEN the node before the cut keeps the forward estimate (ds = 0,
// Ps = P_post) and interpolation does not cross the cut.
TEST(InsSmoother, CutEndsTheChain) {
  Node a, b;
  a.t_us = 1000;
  a.p_prior = a.p_post = Mat::Identity();
  b.t_us = 2000;
  b.p_prior = b.p_post = 2.0 * Mat::Identity();
  b.dx = Vec::Constant(0.3);
  b.linked = false;
  const Smoothed sb = mi::RtsEnd(b);
  Smoothed sa;
  EXPECT_FALSE(mi::RtsStep(a, b, sb, &sa));
  EXPECT_EQ(sa.ds, Vec::Zero());
  EXPECT_EQ(sa.ps, a.p_post);
  const mi::SmoothedPoint<double, kS> pa = mi::PointOf(sa), pb = mi::PointOf(sb);
  EXPECT_EQ((mi::CorrectionAt<double, kS>(1500, pa, &pb)), Vec::Zero());
  // Linked: the same pair is smoothed and interpolation runs from a.ds to b's prior correction.
  b.linked = true;
  const Smoothed sb2 = mi::RtsEnd(b);
  EXPECT_TRUE(mi::RtsStep(a, b, sb2, &sa));
  const mi::SmoothedPoint<double, kS> pa2 = mi::PointOf(sa), pb2 = mi::PointOf(sb2);
  const Vec mid = mi::CorrectionAt<double, kS>(1500, pa2, &pb2);
  EXPECT_NEAR(mid(0), 0.5 * (sa.ds(0) + sb2.ds_prior(0)), 1e-15);
  // A non-positive-definite prior is a cut too, never NaN.
  b.p_prior = -Mat::Identity();
  EXPECT_FALSE(mi::RtsStep(a, b, sb2, &sa));
  EXPECT_TRUE(sa.ds.allFinite());
}

struct SampleErr {
  uint64_t t_us;
  Eigen::Matrix<double, 9, 1> err;  // truth - forward estimate: dp, dv, phi
};

// One smoothed drive: forward errors per sample, the nodes, the smoothed nodes.
struct SmoothedDrive {
  std::vector<SampleErr> samples;
  std::vector<Node> nodes;
  std::vector<Smoothed> smoothed;
  int cuts = 0;
};

SmoothedDrive RunSmoothed(const SimConfig& c, const mi::InsParams<double>& p) {
  SmoothedDrive d;
  mi::SmootherTap<double, kS> tap;
  tap.ctx = &d.nodes;
  tap.sink = [](void* ctx, const Node& n) { static_cast<std::vector<Node>*>(ctx)->push_back(n); };
  Sim<double> sim(c, p);
  sim.mutable_filter().SetSmootherTap(&tap);
  sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
    const mi::InsOutput<double> o = f.Output();
    const Errors e = ErrorsOf(s, o, sim.trajectory());
    SampleErr se;
    se.t_us = o.t_us;
    se.err << e.dp, e.dv, e.phi;
    d.samples.push_back(se);
  });
  d.smoothed = Backward(d.nodes, &d.cuts);
  return d;
}

// The smoothed error of every sample (first order: truth - (estimate + correction)).
std::vector<Eigen::Matrix<double, 9, 1>> SmoothedErrors(const SmoothedDrive& d) {
  std::vector<Eigen::Matrix<double, 9, 1>> out;
  size_t j = 0;
  for (const SampleErr& se : d.samples) {
    while (j + 1 < d.smoothed.size() && d.smoothed[j + 1].t_us <= se.t_us) ++j;
    const mi::SmoothedPoint<double, kS> a = mi::PointOf(d.smoothed[j]);
    const mi::SmoothedPoint<double, kS> b = j + 1 < d.smoothed.size() ? mi::PointOf(d.smoothed[j + 1]) : a;
    const Vec ds = mi::CorrectionAt(se.t_us, a, j + 1 < d.smoothed.size() ? &b : nullptr);
    out.push_back(se.err - ds.head<9>());
  }
  return out;
}

// GIVEN M drives with biases drawn from the filter's prior, matched noise and a 30 s GNSS outage
// THEN the smoothed NEES (position, velocity, attitude at the first GNSS epoch after t = 20, 30, ..., 110 s)
// is inside the chi-square 99% interval, the smoothed position error is below the forward one, and inside the
// outage the smoothed drift is a fraction of the forward drift (both ends of the outage constrain it).
TEST(InsSmoother, SmoothedDrivesConsistentAndBetter) {
  const int runs = 6, checkpoints = 10;
  std::vector<double> nees_sum(checkpoints, 0.0);
  std::mt19937 draw(43);
  double fwd_sq = 0, sm_sq = 0, fwd_outage = 0, sm_outage = 0;
  long n_sq = 0;
  for (int r = 0; r < runs; ++r) {
    SimConfig c;
    c.duration_s = 120;
    c.outage_start = 60;
    c.outage_end = 90;
    c.seed = 200u + static_cast<unsigned>(r);
    mi::InsParams<double> p = NeesParams<double>(c);
    DrawBiasesFromPrior(p, &draw, &c);
    const SmoothedDrive d = RunSmoothed(c, p);
    ASSERT_GT(d.nodes.size(), 400u);
    EXPECT_EQ(d.cuts, 0);
    const std::vector<Eigen::Matrix<double, 9, 1>> es = SmoothedErrors(d);
    double fo = 0, so = 0;
    for (size_t k = 0; k < es.size(); ++k) {
      const double t = static_cast<double>(d.samples[k].t_us - 1000000) * 1e-6;
      const double hf = d.samples[k].err.head<2>().norm(), hs = es[k].head<2>().norm();
      if (t > 10) {
        fwd_sq += hf * hf;
        sm_sq += hs * hs;
        ++n_sq;
      }
      if (t > 60 && t < 90) {
        fo = std::max(fo, hf);
        so = std::max(so, hs);
      }
    }
    fwd_outage += fo / runs;
    sm_outage += so / runs;
    // NEES at nodes (their smoothed covariance is exact there).
    int next = 0;
    size_t k = 0;
    for (size_t i = 0; i < d.smoothed.size() && next < checkpoints; ++i) {
      const double t = static_cast<double>(d.smoothed[i].t_us - 1000000) * 1e-6;
      if (t + 1e-9 < 20.0 + 10.0 * next) continue;
      while (k < d.samples.size() && d.samples[k].t_us < d.smoothed[i].t_us) ++k;
      ASSERT_LT(k, d.samples.size());
      ASSERT_EQ(d.samples[k].t_us, d.smoothed[i].t_us);
      const Eigen::Matrix<double, 9, 1> e = d.samples[k].err - d.smoothed[i].ds.head<9>();
      const Eigen::Matrix<double, 9, 9> ps = d.smoothed[i].ps.topLeftCorner<9, 9>();
      nees_sum[static_cast<size_t>(next)] += e.dot(ps.ldlt().solve(e));
      ++next;
    }
    ASSERT_EQ(next, checkpoints);
  }
  double nees_mean = 0;
  for (double v : nees_sum) nees_mean += v / (runs * checkpoints);
  std::printf("smoothed NEES mean %.2f (9 dof)\n", nees_mean);
  EXPECT_EQ(NeesInconsistency(nees_sum, runs, 9), "");
  const double fwd_rms = std::sqrt(fwd_sq / static_cast<double>(n_sq));
  const double sm_rms = std::sqrt(sm_sq / static_cast<double>(n_sq));
  std::printf("horizontal RMS forward %.3f m smoothed %.3f m; outage max forward %.2f m smoothed %.2f m\n",
              fwd_rms, sm_rms, fwd_outage, sm_outage);
  EXPECT_LT(sm_rms, 0.8 * fwd_rms);
  EXPECT_LT(sm_outage, 0.5 * fwd_outage);
}

// GIVEN the same drive with and without a tap THEN the forward estimates are identical (the tap only copies
// and multiplies matrices beside the filter).
TEST(InsSmoother, TapLeavesTheFilterUnchanged) {
  SimConfig c;
  c.duration_s = 40;
  c.mag = true;
  c.outage_start = 20;
  c.outage_end = 25;
  const mi::InsParams<double> p = MatchedParams<double>(c);
  std::vector<mi::InsOutput<double>> with, without;
  {
    Sim<double> sim(c, p);
    sim.Run([&](const TruthState&, const mi::InsFilter<double>& f) { without.push_back(f.Output()); });
  }
  std::vector<Node> nodes;
  mi::SmootherTap<double, kS> tap;
  tap.ctx = &nodes;
  tap.sink = [](void* ctx, const Node& n) { static_cast<std::vector<Node>*>(ctx)->push_back(n); };
  Sim<double> sim(c, p);
  sim.mutable_filter().SetSmootherTap(&tap);
  sim.Run([&](const TruthState&, const mi::InsFilter<double>& f) { with.push_back(f.Output()); });
  ASSERT_EQ(with.size(), without.size());
  for (size_t i = 0; i < with.size(); ++i) {
    ASSERT_EQ(with[i].lat_rad, without[i].lat_rad) << i;
    ASSERT_EQ(with[i].vel_ned_mps, without[i].vel_ned_mps) << i;
    ASSERT_EQ(with[i].q_ned_from_body.coeffs(), without[i].q_ned_from_body.coeffs()) << i;
  }
  // Nodes: the start, every GNSS epoch outside the outage and magnetometer sample (10 Hz), in time order.
  ASSERT_GT(nodes.size(), 300u);
  EXPECT_FALSE(nodes.front().linked);
  for (size_t i = 1; i < nodes.size(); ++i) EXPECT_GE(nodes[i].t_us, nodes[i - 1].t_us);
  EXPECT_EQ(tap.nodes, nodes.size());
}

}  // namespace
