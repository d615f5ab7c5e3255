#pragma once
// The campaign runner on Slurm (issue 14): a batch of runs as one `sbatch` job array, one task per
// run, `%concurrency` as the array's limit. Each task runs its job's argv with its output in
// <folder>/shoal-run.log and leaves its exit code in <folder>/slurm-exit (written atomically);
// the engine polls those files and `squeue`, and reports a task that left the queue without an
// exit code as failed (killed by Slurm, node lost). The Slurm commands are those on PATH, talking
// to the cluster SLURM_CONF names (or the default one).
//
// A campaign killed while its array runs leaves the tasks to Slurm: the next run() of the same
// work folder first cancels (`scancel`) every array it submitted before, so a resumed campaign
// never shares a run folder with a task of the old one.
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "shoal/ann_tuner/campaign.hpp"

namespace shoal::ann_tuner {

struct SlurmOptions {
  unsigned concurrency = 1;                                         // tasks at once, >= 1
  std::filesystem::path work_dir;                                   // job scripts, slurm-jobs.txt
  std::string job_name = "shoal";                                   // sbatch --job-name
  std::chrono::milliseconds poll = std::chrono::milliseconds(500);  // how often to look
};

class SlurmEngine final : public RunEngine {
 public:
  // @throws std::invalid_argument for concurrency 0 or an empty work_dir
  explicit SlurmEngine(SlurmOptions options);
  // @throws std::runtime_error when sbatch refuses the array (its message included)
  void run(const std::vector<RunJob>& jobs, const std::function<void(const RunJob&)>& on_started,
           const std::function<void(const RunJob&, int wait_status)>& on_finished) override;

 private:
  SlurmOptions options_;
  unsigned batch_ = 0;
};

// The engine `--engine` names: "local" (a LocalPool of `jobs`) or "slurm" (a SlurmEngine whose
// arrays run `jobs` tasks at once, its scripts under work_dir). @throws std::invalid_argument
// for another name.
std::unique_ptr<RunEngine> make_run_engine(const std::string& engine, unsigned jobs,
                                           const std::filesystem::path& work_dir, const std::string& job_name);

// The exit code file a Slurm task leaves in its run folder.
inline constexpr const char* kSlurmExitFile = "slurm-exit";

}  // namespace shoal::ann_tuner
