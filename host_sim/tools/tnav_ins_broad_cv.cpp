// `tnav ins broad-cv DIR`: see tnav_ins_broad_cv.hpp.
#include "host_sim/tools/tnav_ins_broad_cv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "host_sim/tools/tnav_ins_broad.hpp"
#include "math/ins/attitude_filter.hpp"
#include "math/units.hpp"

namespace tn::host {
namespace {

using Params = math::ins::AttitudeFilterParams<double>;
using Filter = math::ins::AttitudeFilter<double>;

// One tuning value searched, with its candidates (up to four).
struct Axis {
  const char* name;
  double Params::*member;
  int count;
  double values[4];
};

// The values that were tuned by hand on the trials ("noise" and time constants of the low-passed signals);
// the sensor's own figures (gyro noise and bias) are not searched.
const Axis kAxes[] = {
    {"acc_tau_s", &Params::acc_tau_s, 3, {2.0, 3.0, 4.5}},
    {"acc_dyn_gain", &Params::acc_dyn_gain, 4, {0.08, 0.15, 0.3, 0.6}},
    {"mag_tau_s", &Params::mag_tau_s, 3, {0.5, 1.0, 2.0}},
    {"mag_std_rad", &Params::mag_std_rad, 4, {0.15, 0.25, 0.4, 0.6}},
    {"mag_norm_rel_th", &Params::mag_norm_rel_th, 4, {0.06, 0.1, 0.15, 0.22}},
};
constexpr int kNumAxes = static_cast<int>(sizeof kAxes / sizeof kAxes[0]);

bool SameSearched(const Params& a, const Params& b) {
  for (const Axis& ax : kAxes) {
    if (a.*ax.member != b.*ax.member) return false;
  }
  return true;
}

// "full": every combination (576 points); "axes": the defaults and each axis varied alone. The
// defaults (AttitudeFilterParams) are always a point; *default_index says which.
std::vector<Params> MakeGrid(const std::string& kind, int* default_index) {
  std::vector<Params> grid;
  const Params d;
  if (kind == "full") {
    int n = 1;
    for (const Axis& ax : kAxes) n *= ax.count;
    for (int i = 0; i < n; ++i) {
      Params p;
      int k = i;
      for (int a = kNumAxes - 1; a >= 0; k /= kAxes[a].count, --a) {
        p.*kAxes[a].member = kAxes[a].values[k % kAxes[a].count];
      }
      grid.push_back(p);
    }
  } else {
    grid.push_back(d);
    for (const Axis& ax : kAxes) {
      for (int k = 0; k < ax.count; ++k) {
        Params p;
        p.*ax.member = ax.values[k];
        if (!SameSearched(p, d)) grid.push_back(p);
      }
    }
  }
  *default_index = -1;
  for (std::size_t g = 0; g < grid.size(); ++g) {
    if (SameSearched(grid[g], d)) *default_index = static_cast<int>(g);
  }
  if (*default_index < 0) {
    *default_index = static_cast<int>(grid.size());
    grid.push_back(d);
  }
  return grid;
}

std::string Label(const Params& p, bool json) {
  std::string s;
  char buf[64];
  for (const Axis& ax : kAxes) {
    if (json) {
      std::snprintf(buf, sizeof buf, "%s\"%s\": %g", s.empty() ? "" : ", ", ax.name, p.*ax.member);
    } else {
      std::snprintf(buf, sizeof buf, "%s%s %g", s.empty() ? "" : "  ", ax.name, p.*ax.member);
    }
    s += buf;
  }
  return json ? "{" + s + "}" : s;
}

// Runs every grid point on one trial (one pass over the file, as `tnav ins --imu-format broad` runs one: FLU
// sensor frame, the first sample aligns) and fills total[g], the RMS of BROAD's total error (deg) over the
// movement samples with truth. Returns "" or the error.
std::string ScoreTrial(const std::string& path, const std::vector<Params>& grid, std::vector<double>* total) {
  BroadReader reader;
  std::string e = reader.Open(path);
  if (e.empty() && !reader.has_truth_columns()) e = path + ": no opt_q* columns to score against";
  if (!e.empty()) return e;
  std::vector<Filter> filters;
  filters.reserve(grid.size());
  for (const Params& p : grid) filters.emplace_back(p);
  std::vector<double> sum(grid.size(), 0.0);
  long n = 0;
  double last_t = 0;
  bool started = false;
  BroadRow r;
  int rc;
  while ((rc = reader.Next(&r)) == 1) {
    const Eigen::Vector3d g(r.gyr_radps.x(), -r.gyr_radps.y(), -r.gyr_radps.z());
    const Eigen::Vector3d a(r.acc_mps2.x(), -r.acc_mps2.y(), -r.acc_mps2.z());
    const Eigen::Vector3d m(r.mag_ut.x(), -r.mag_ut.y(), -r.mag_ut.z());
    const double dt = started ? r.t_s - last_t : 0.01;
    const bool scored = r.movement && r.has_truth;
    for (std::size_t k = 0; k < filters.size(); ++k) {
      if (!filters[k].Update(dt, g, a, m, true)) {
        return path + " line " + std::to_string(r.line) + ": sample rejected by the filter";
      }
      if (scored) {
        const double err =
            BroadErrorOf(EnuFluFromNedFrd(filters[k].q_ned_from_body()), r.q_enu_from_sensor).total_rad;
        sum[k] += err * err;
      }
    }
    n += scored ? 1 : 0;
    last_t = r.t_s;
    started = true;
  }
  if (rc < 0) return reader.error();
  if (n == 0) return path + ": no movement sample with truth";
  total->resize(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    (*total)[k] = std::sqrt(sum[k] / static_cast<double>(n)) / math::kRadPerDeg;
  }
  return "";
}

// Training error of point g without trial skip (-1: none): the mean over the groups present of the group
// means.
double TrainingError(const std::vector<std::vector<double>>& score, const std::vector<bool>& disturbed,
                     std::size_t g, int skip) {
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  for (std::size_t t = 0; t < score.size(); ++t) {
    if (static_cast<int>(t) == skip) continue;
    sum[disturbed[t] ? 1 : 0] += score[t][g];
    ++n[disturbed[t] ? 1 : 0];
  }
  double e = 0;
  int groups = 0;
  for (int k = 0; k < 2; ++k) {
    if (n[k] > 0) {
      e += sum[k] / n[k];
      ++groups;
    }
  }
  return groups > 0 ? e / groups : 0.0;
}

int ArgMin(const std::vector<std::vector<double>>& score, const std::vector<bool>& disturbed, int skip) {
  int best = -1;
  double best_e = INFINITY;
  for (std::size_t g = 0; !score.empty() && g < score[0].size(); ++g) {
    const double e = TrainingError(score, disturbed, g, skip);
    if (e < best_e) {  // strict: ties keep the earlier point
      best_e = e;
      best = static_cast<int>(g);
    }
  }
  return best;
}

struct Trial {
  std::string path, name;
  bool disturbed = false;
};

// The .csv files of DIR, sorted by name; the group from the name (BROAD's "disturbed" / "undisturbed").
std::string ListTrials(const std::string& dir, std::vector<Trial>* trials) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return dir + ": not a directory";
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::filesystem::path& p = entry.path();
    if (p.extension() != ".csv") continue;
    Trial t;
    t.path = p.string();
    t.name = p.stem().string();
    t.disturbed =
        t.name.find("undisturbed") == std::string::npos && t.name.find("disturbed") != std::string::npos;
    trials->push_back(t);
  }
  if (ec) return dir + ": " + ec.message();
  if (trials->size() < 2) return dir + ": needs at least two BROAD trials (*.csv) for leave-one-out";
  std::sort(trials->begin(), trials->end(), [](const Trial& a, const Trial& b) { return a.name < b.name; });
  return "";
}

struct CvRun {
  std::vector<Trial> trials;
  std::vector<Params> grid;
  int default_index = -1;
  std::vector<std::vector<double>> score;
  BroadLoo loo;
};

// Per group: the mean of a per-trial figure.
void GroupMeans(const CvRun& cv, const std::vector<double>& per_trial, double mean[2]) {
  int n[2] = {0, 0};
  mean[0] = mean[1] = 0;
  for (std::size_t t = 0; t < cv.trials.size(); ++t) {
    mean[cv.trials[t].disturbed ? 1 : 0] += per_trial[t];
    ++n[cv.trials[t].disturbed ? 1 : 0];
  }
  for (int k = 0; k < 2; ++k) mean[k] = n[k] > 0 ? mean[k] / n[k] : std::nan("");
}

void Print(const CvRun& cv, bool json) {
  std::vector<double> in_default, in_chosen;
  for (const auto& row : cv.score) {
    in_default.push_back(row[static_cast<std::size_t>(cv.default_index)]);
    in_chosen.push_back(row[static_cast<std::size_t>(cv.loo.chosen_all)]);
  }
  double md[2], mc[2], mo[2];
  GroupMeans(cv, in_default, md);
  GroupMeans(cv, in_chosen, mc);
  GroupMeans(cv, cv.loo.held_out, mo);
  const char* group[2] = {"undisturbed", "disturbed"};
  if (json) {
    std::printf("{\"grid_points\": %zu, \"trials\": [", cv.grid.size());
    for (std::size_t t = 0; t < cv.trials.size(); ++t) {
      std::printf(
          "%s{\"name\": \"%s\", \"group\": \"%s\", \"default_total_deg\": %.4f, "
          "\"chosen_total_deg\": %.4f, \"held_out_total_deg\": %.4f, \"held_out_params\": %s}",
          t ? ", " : "", cv.trials[t].name.c_str(), group[cv.trials[t].disturbed], in_default[t],
          in_chosen[t], cv.loo.held_out[t],
          Label(cv.grid[static_cast<std::size_t>(cv.loo.chosen[t])], true).c_str());
    }
    std::printf("], \"groups\": {");
    for (int k = 0; k < 2; ++k) {
      std::printf(
          "%s\"%s\": {\"default_total_deg\": %.4f, \"chosen_total_deg\": %.4f, "
          "\"held_out_total_deg\": %.4f}",
          k ? ", " : "", group[k], md[k], mc[k], mo[k]);
    }
    std::printf("}, \"chosen\": %s, \"chosen_is_default\": %s}\n",
                Label(cv.grid[static_cast<std::size_t>(cv.loo.chosen_all)], true).c_str(),
                cv.loo.chosen_all == cv.default_index ? "true" : "false");
    return;
  }
  std::printf(
      "%zu grid points, %zu trials; total RMS (deg): defaults, the choice over all trials, held out\n",
      cv.grid.size(), cv.trials.size());
  for (std::size_t t = 0; t < cv.trials.size(); ++t) {
    std::printf("%-44s %-11s %7.3f %7.3f %7.3f  (%s)\n", cv.trials[t].name.c_str(),
                group[cv.trials[t].disturbed], in_default[t], in_chosen[t], cv.loo.held_out[t],
                Label(cv.grid[static_cast<std::size_t>(cv.loo.chosen[t])], false).c_str());
  }
  for (int k = 0; k < 2; ++k) {
    std::printf("mean, %-11s defaults %.3f  choice %.3f  held out %.3f\n", group[k], md[k], mc[k], mo[k]);
  }
  std::printf("choice over all trials: %s%s\n",
              Label(cv.grid[static_cast<std::size_t>(cv.loo.chosen_all)], false).c_str(),
              cv.loo.chosen_all == cv.default_index ? " (the defaults)" : "");
}

int CvArgError(const std::string& msg) {
  std::fprintf(stderr, "tnav ins broad-cv: error: %s\n", msg.c_str());
  return 2;
}

}  // namespace

BroadLoo BroadLeaveOneOut(const std::vector<std::vector<double>>& score, const std::vector<bool>& disturbed) {
  BroadLoo r;
  for (std::size_t h = 0; h < score.size(); ++h) {
    const int g = ArgMin(score, disturbed, static_cast<int>(h));
    r.chosen.push_back(g);
    r.held_out.push_back(g >= 0 ? score[h][static_cast<std::size_t>(g)] : std::nan(""));
  }
  r.chosen_all = ArgMin(score, disturbed, -1);
  return r;
}

int RunInsBroadCv(int argc, char** argv) {
  std::string dir, grid_kind = "full";
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: tnav ins broad-cv DIR [--grid full|axes] [--json]\n"
          "Leave-one-out cross-validation of the attitude filter's tuning values over the BROAD\n"
          "trials (*.csv) in DIR. docs/estimator_attitude.md.\n");
      return 0;
    }
    if (a == "--json") {
      json = true;
    } else if (a == "--grid") {
      if (i + 1 >= argc) return CvArgError("--grid needs full or axes");
      grid_kind = argv[++i];
      if (grid_kind != "full" && grid_kind != "axes")
        return CvArgError("--grid must be full or axes, not '" + grid_kind + "'");
    } else if (a.rfind("--", 0) == 0) {
      return CvArgError("unknown option '" + a + "'");
    } else if (dir.empty()) {
      dir = a;
    } else {
      return CvArgError("unexpected argument '" + a + "'");
    }
  }
  if (dir.empty()) return CvArgError("needs DIR (a folder of BROAD trials)");
  CvRun cv;
  std::string e = ListTrials(dir, &cv.trials);
  cv.grid = MakeGrid(grid_kind, &cv.default_index);
  for (std::size_t t = 0; e.empty() && t < cv.trials.size(); ++t) {
    cv.score.emplace_back();
    e = ScoreTrial(cv.trials[t].path, cv.grid, &cv.score.back());
  }
  if (!e.empty()) {
    std::fprintf(stderr, "tnav ins broad-cv: error: %s\n", e.c_str());
    return 1;
  }
  std::vector<bool> disturbed;
  for (const Trial& t : cv.trials) disturbed.push_back(t.disturbed);
  cv.loo = BroadLeaveOneOut(cv.score, disturbed);
  Print(cv, json);
  return 0;
}

}  // namespace tn::host
