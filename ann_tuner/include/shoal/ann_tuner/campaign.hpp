#pragma once
// The campaign runner (issue 12, step 2), for the tuner and for later parameter sweeps: one
// `shoal run` per parameter vector, several at once, each finished run appended to a CSV at
// once (fsync), resumable after a kill without rerunning anything.
//
//   SimulationCommand  what one run is: `<bin>/shoal run SCENARIO --mode M --seed S
//                      --set potentials.X=v ... --runs-dir <runs>/<index> --no-plots`
//   RunJob, RunEngine  a batch of child runs (argv and folder each), reported as each finishes;
//                      LocalPool runs them as child processes on this machine (a Slurm engine
//                      can take its place: it needs only run()). The tuner's campaign and
//                      `shoal sweep` both hand it jobs.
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
  // The same for a run of this seed with more `--set`s after `sets` (a sweep's grid values).
  std::vector<std::string> argv(std::uint64_t seed, const std::vector<std::string>& more_sets,
                                const std::filesystem::path& run_parent) const;
};

// A finished run's result from its folder under run_parent, given how the child ended
// (a waitpid status); never throws for a bad run, which becomes status failed with a reason.
RunResult collect_run(const RunRequest& request, const std::filesystem::path& run_parent, int wait_status);

// The run folder `shoal run` created under run_parent (the one with a manifest.json).
std::optional<std::filesystem::path> find_run_folder(const std::filesystem::path& run_parent);

// Runs one of the tuner's plot scripts (ann_tuner/<script>, under $SHOAL_SOURCE_DIR when set)
// on args through run_python_script (Debian's python3, isolated); returns whether it exited 0.
bool run_plot_script(const std::string& script, const std::vector<std::string>& args);

// Deletes a run folder's CSV records, keeping scenario, manifest, metrics, report and logs.
void prune_run_records(const std::filesystem::path& run_parent);

// Readies a run's folder just before it starts: whatever a killed campaign left there is ended
// (`shoal down`, lockstep) and removed, and the folder made anew.
void prepare_run_folder(const std::filesystem::path& shoal_binary, const std::string& mode,
                        const std::filesystem::path& run_parent);

// The folder name of run `index` under a campaign's runs folder: 0007.
std::string run_folder_name(std::size_t index);

// One child run of a batch.
struct RunJob {
  std::size_t index = 0;          // its identity in the batch's CSV
  std::filesystem::path folder;   // its `--runs-dir`; the child's output goes to shoal-run.log in it
  std::vector<std::string> argv;  // argv[0]: the `shoal` binary, by path
};

class RunEngine {
 public:
  virtual ~RunEngine() = default;
  // Runs every job, in any order and several at once. on_started (just before the job starts)
  // and on_finished (with how the child ended, a waitpid status) are called once per job, on the
  // calling thread.
  virtual void run(const std::vector<RunJob>& jobs, const std::function<void(const RunJob&)>& on_started,
                   const std::function<void(const RunJob&, int wait_status)>& on_finished) = 0;
};

class LocalPool final : public RunEngine {
 public:
  explicit LocalPool(unsigned jobs);  // jobs >= 1
  void run(const std::vector<RunJob>& jobs, const std::function<void(const RunJob&)>& on_started,
           const std::function<void(const RunJob&, int wait_status)>& on_finished) override;

 private:
  unsigned jobs_;
};

// A progress bar with ETA on stderr: one rewritten line on a terminal, a line per run otherwise.
class ProgressBar {
 public:
  // prefix: the tool, e.g. "shoal-tuner"
  ProgressBar(std::string label, std::size_t total, std::size_t already_done, std::string prefix = "shoal-tuner");
  // ok: the run ended as hoped (the line counts the others as "not ok")
  void finished(bool ok);
  void done();

 private:
  void print(bool final_line);
  std::string label_;
  std::string prefix_;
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
