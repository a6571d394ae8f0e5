#pragma once
// The run folder's format (timeseries.csv's columns, summary.json's version key), as
// scripts/run_folder.json declares it once for the C++ writer and the Python readers alike.

#include <cstddef>
#include <string>
#include <vector>

namespace coop {

/// The format's version, written into summary.json under runFolderVersionKey().
int runFolderVersion();
/// "run_folder_version".
const std::string& runFolderVersionKey();
/// timeseries.csv's column names, in order, for `agents` arms of `joints` joints each.
std::vector<std::string> timeseriesColumns(std::size_t agents, std::size_t joints);

}  // namespace coop
