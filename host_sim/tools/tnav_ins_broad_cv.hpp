// `tnav ins broad-cv DIR`: the attitude filter's tuning values (math/ins/attitude_filter.hpp) chosen by
// leave-one-out cross-validation over the BROAD trials in DIR, and the out-of-sample error that choice gives.
// docs/estimator_attitude.md ("Cross-validation") has the method, the command and the figures.
//
// Every grid point is run on every trial in one pass over the file (one filter per point, each fed the same
// sample; memory grows with the grid, not with the file), scored with BROAD's metric (tnav_ins_broad.hpp)
// over the trial's movement samples. Then, for each trial held out in turn, the point with the lowest
// training error (the mean of the two group means, undisturbed and disturbed, over the other trials, so the
// three disturbed trials weigh as much as the six undisturbed) is chosen and scored on the held-out trial.
#pragma once

#include <string>
#include <vector>

namespace tn::host {

/// `tnav ins broad-cv DIR [--grid full|axes] [--json]`; argv[0] ("broad-cv") is skipped. Returns 0, 1 (no
/// trials, unreadable trial) or 2 (bad arguments), errors on stderr.
int RunInsBroadCv(int argc, char** argv);

/// The leave-one-out choice over a score matrix. score[t][g]: the total RMS error of trial t at grid point g;
/// disturbed[t]: the trial's group. chosen[h] is the point of lowest training error without trial h,
/// held_out[h] = score[h][chosen[h]]; chosen_all is the point of lowest error over every trial (the default
/// the cross-validation recommends). Training error: the mean over the groups present of each group's mean.
struct BroadLoo {
  std::vector<int> chosen;
  std::vector<double> held_out;
  int chosen_all = -1;
};
BroadLoo BroadLeaveOneOut(const std::vector<std::vector<double>>& score, const std::vector<bool>& disturbed);

}  // namespace tn::host
