#pragma once
// The campaign runner (issue 12, step 2), for the tuner and for later parameter sweeps: one
// `shoal run` per parameter vector, several at once, each finished run appended to a CSV at
// once (fsync), resumable after a kill without rerunning anything.
//
//   SimulationCommand  what one run is: `<bin>/shoal run SCENARIO --mode M --seed S
//                      --set potentials.X=v ... --runs-dir <runs>/<index> --no-plots`
//   RunEngine          runs a batch of requests and reports each as it finishes; LocalPool
//                      runs them as child processes on this machine (a Slurm engine can take
//                      its place later: it needs only run())
//   Campaign           a CSV plus a runs folder: skips the rows already there, appends each
//                      new one, and ends with the rows sorted by design index
//
// Every child gets its own process group and PR_SET_PDEATHSIG(SIGKILL), so a killed campaign
// takes its runs with it. In lockstep mode each `shoal run` leases its own DDS domain
// (common/domain_allocator.hpp) for as long as it lives, so concurrent runs never meet.
#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shoal/ann_tuner/dataset.hpp"

namespace shoal::ann_tuner {

struct SimulationCommand {
  std::filesystem::path shoal_binary;    // the launcher, `<bin>/shoal`
  std::filesystem::path scenario;        // scenario YAML
  std::string mode = "inprocess";        // inprocess | lockstep
  std::vector<std::string> sets;         // more `--set key=value` for every run (e.g. run.duration_s=20)
  bool keep_records = false;             // keep the CSV records and draw the run's plots

  // The child's argv for one request whose run folder goes under run_parent.
  std::vector<std::string> argv(const RunRequest& request, const std::filesystem::path& run_parent) const;
};

// A finished run's result from its folder under run_parent, given how the child ended
// (a waitpid status); never throws for a bad run, which becomes status failed with a reason.
RunResult collect_run(const RunRequest& request, const std::filesystem::path& run_parent, int wait_status);

// Deletes a run folder's CSV records, keeping scenario, manifest, metrics, report and logs.
void prune_run_records(const std::filesystem::path& run_parent);

class RunEngine {
 public:
  virtual ~RunEngine() = default;
  // Runs every request, in any order and several at once; on_started and on_finished are
  // called once per request, on the calling thread. run_parent(request) is its folder.
  virtual void run(const std::vector<RunRequest>& requests, const SimulationCommand& command,
                   const std::function<std::filesystem::path(const RunRequest&)>& run_parent,
                   const std::function<void(const RunRequest&)>& on_started,
                   const std::function<void(const RunResult&)>& on_finished) = 0;
};

class LocalPool final : public RunEngine {
 public:
  explicit LocalPool(unsigned jobs);  // jobs >= 1
  void run(const std::vector<RunRequest>& requests, const SimulationCommand& command,
           const std::function<std::filesystem::path(const RunRequest&)>& run_parent,
           const std::function<void(const RunRequest&)>& on_started,
           const std::function<void(const RunResult&)>& on_finished) override;

 private:
  unsigned jobs_;
};

// A progress bar with ETA on stderr: one rewritten line on a terminal, a line per run otherwise.
class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total, std::size_t already_done);
  void finished(const RunResult& result);
  void done();

 private:
  void print(bool final_line);
  std::string label_;
  std::size_t total_, already_, finished_ = 0, failed_ = 0;
  std::chrono::steady_clock::time_point start_;
  bool tty_;
};

struct CampaignFiles {
  std::filesystem::path csv;       // dataset.csv
  std::filesystem::path runs_dir;  // run folders, one subfolder per design index
  std::filesystem::path log;       // runs.log: "start <index>" / "done <index> <status>" lines
};

class Campaign {
 public:
  explicit Campaign(CampaignFiles files);
  // The rows already in the CSV (a torn last line is cut off the file); InputError when a row
  // does not belong to `requests` (another design).
  std::vector<RunResult> done_rows(const std::vector<RunRequest>& requests) const;
  // Runs every request not in the CSV yet and returns all rows, sorted by design index.
  std::vector<RunResult> run(const std::vector<RunRequest>& requests, RunEngine& engine,
                             const SimulationCommand& command, const std::string& label);
  const CampaignFiles& files() const { return files_; }

 private:
  CampaignFiles files_;
};

}  // namespace shoal::ann_tuner
