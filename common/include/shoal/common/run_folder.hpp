#pragma once
// A run folder and its manifest (DESIGN.md, "Run records"). The manifest (manifest.json) says
// what ran: version, scenario, seeds, command line, host, DDS domain id, and `finished: false`
// until the run has ended, so a crashed run is recognisable. It is rewritten atomically.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace shoal {

class RunFolder {
 public:
  // Creates <base>/<UTC yyyymmdd-hhmmss>-<name>-s<seed>[-n] and writes the first manifest.
  static RunFolder create(const std::filesystem::path& base, const std::string& name, uint64_t seed,
                          const std::vector<std::string>& command_line);
  // Opens an existing run folder (its manifest must be readable).
  static RunFolder open(const std::filesystem::path& dir);

  const std::filesystem::path& path() const { return path_; }
  nlohmann::json& manifest() { return manifest_; }
  const nlohmann::json& manifest() const { return manifest_; }
  // Writes manifest.json (temp file + rename).
  void save() const;
  // Sets finished: true with its outcome and end time, and saves.
  void mark_finished(bool success);

 private:
  RunFolder(std::filesystem::path path, nlohmann::json manifest);
  std::filesystem::path path_;
  nlohmann::json manifest_;
};

// Writes text to path through a temp file and a rename, so readers never see half a file.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

// A run folder as fault commands name it (FaultCommand.run) and the swarm compares it: absolute,
// symbolic links resolved as far as the path exists, lexically normal; the absolute path as
// given when it cannot be resolved. `shoal fault` and the swarm's RunGuard both use it, so one
// folder always gives one text.
std::string run_folder_identity(const std::filesystem::path& dir);

// UTC wall time as ISO 8601, e.g. 2026-12-13T08:13:08Z.
std::string utc_now_iso8601();
// UTC wall time as the stamp that starts a folder name, e.g. 20261213-081308.
std::string utc_now_stamp();

}  // namespace shoal
