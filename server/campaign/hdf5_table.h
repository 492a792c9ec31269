// A campaign's rows as an HDF5 file (docs/campaign.md, "Output"): one 1-D dataset per column in
// the group /runs, so that a data engineer loads any column directly (h5py, pandas via PyTables,
// MATLAB, Julia, the HDF5 tools) without parsing text. HDF5 because Debian 12 packages it
// (libhdf5-dev; Apache Arrow and Parquet it does not), it is self-describing, and every analysis
// environment of the field reads it.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace parasim::campaign {

struct Hdf5Table {
  std::vector<std::string> number_names;            ///< dataset names under /runs
  std::vector<std::vector<double>> number_columns;  ///< one per name, all of the same length
  std::vector<std::string> text_names;              ///< variable-length string datasets
  std::vector<std::vector<std::string>> text_columns;
  /// Attributes of the root group (e.g. the campaign file, the master seed), as text.
  std::vector<std::pair<std::string, std::string>> attributes;
};

/// Writes `table` to a new file at `path` (replaced if it exists). NaN stays NaN (a run without
/// that outcome). The error names the file and what failed.
Status WriteHdf5Table(const std::string& path, const Hdf5Table& table);

/// Reads back one number column (for tests and tools).
StatusOr<std::vector<double>> ReadHdf5Column(const std::string& path, const std::string& name);

}  // namespace parasim::campaign
