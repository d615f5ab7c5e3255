#pragma once
// Logging (spdlog): the console (stderr) plus, when a run folder is given, one file per
// process in it: <run_dir>/logs/<process>.log, unless stderr already is that file (the launcher
// sends a child's stderr there), so that each line is in the log once. Levels: SHOAL_LOG_LEVEL (trace, debug, info,
// warn, error) overrides the default of info.
#include <filesystem>
#include <optional>
#include <string>

namespace shoal {

void init_logging(const std::string& process, const std::optional<std::filesystem::path>& run_dir);

}  // namespace shoal
