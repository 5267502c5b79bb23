// tnav ins, writing: the solution files (FILE.nav, FILE.nav.std, FILE.nav.err), written beside their names
// and renamed into place only when the whole run succeeded (host_sim/host_io.hpp OutputFile): bad input never
// leaves a partial solution over a good one. The `--json` summary is the engine's (tnav_ins_engine.hpp).
#pragma once

#include <cstdio>
#include <string>

#include "host_sim/host_io.hpp"
#include "host_sim/tools/tnav_ins_smooth.hpp"

namespace tn::host::tools::ins_io {

/// Appends " v" with `decimals` fixed decimals (as %.Nf, ties aside) or " nan".
void AppendFixed(std::string* out, double v, int decimals);

/// The three output files of one run.
class InsOutputFiles {
 public:
  /// Opens PATH, PATH.std and PATH.err (temporaries beside them) and writes their header lines; `scale` adds
  /// the scale-factor columns to PATH.err, `air` the wind and airspeed-scale columns. False with *err when a
  /// file cannot be created.
  bool Open(const std::string& path, bool scale, bool air, std::string* err);
  /// One row in each file (an unaligned row: NaN states in PATH only, as before alignment).
  void WriteRow(const InsRow& r);
  /// Renames the three files into place; false with *err on a failed write.
  bool Commit(std::string* err);

 private:
  tn::host::OutputFile nav_, std_, err_;
  bool scale_ = false, air_ = false;
  std::string line_;
};

}  // namespace tn::host::tools::ins_io
