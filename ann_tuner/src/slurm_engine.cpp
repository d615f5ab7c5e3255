#include "shoal/ann_tuner/slurm_engine.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "shoal/ann_tuner/dataset.hpp"
#include "shoal/common/shell_quote.hpp"

namespace shoal::ann_tuner {
namespace {

struct CommandOutput {
  int exit_code = -1;  // -1: it could not be started, or died of a signal
  std::string text;    // stdout and stderr
};

// Runs argv (looked up on PATH) and returns its output.
CommandOutput capture(const std::vector<std::string>& args) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  std::vector<char*> argv;
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  const pid_t child = ::fork();
  if (child < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (child == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    ::execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[1]);
  CommandOutput out;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    out.text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) out.exit_code = WEXITSTATUS(status);
  return out;
}

std::string first_line(const std::string& text) {
  const auto end = text.find('\n');
  return end == std::string::npos ? text : text.substr(0, end);
}

// Whether Slurm still lists the job (pending, running or completing).
bool queued(const std::string& job_id) {
  const CommandOutput out = capture({"squeue", "--noheader", "--jobs", job_id, "--format", "%i"});
  return out.exit_code == 0 && out.text.find_first_not_of(" \n") != std::string::npos;
}

// The exit code a task left, if it has.
std::optional<int> exit_code_of(const RunJob& job) {
  std::ifstream in(job.folder / kSlurmExitFile);
  int code = 0;
  if (in >> code) return code;
  return std::nullopt;
}

}  // namespace

std::unique_ptr<RunEngine> make_run_engine(const std::string& engine, unsigned jobs,
                                           const std::filesystem::path& work_dir, const std::string& job_name) {
  if (engine == "local") return std::make_unique<LocalPool>(jobs);
  if (engine == "slurm") {
    return std::make_unique<SlurmEngine>(SlurmOptions{.concurrency = jobs, .work_dir = work_dir, .job_name = job_name});
  }
  throw std::invalid_argument("no run engine '" + engine + "' (local, slurm)");
}

SlurmEngine::SlurmEngine(SlurmOptions options) : options_(std::move(options)) {
  if (options_.concurrency < 1) throw std::invalid_argument("a Slurm array needs a concurrency of at least one");
  if (options_.work_dir.empty()) throw std::invalid_argument("a Slurm engine needs a work folder");
}

void SlurmEngine::run(const std::vector<RunJob>& jobs, const std::function<void(const RunJob&)>& on_started,
                      const std::function<void(const RunJob&, int wait_status)>& on_finished) {
  if (jobs.empty()) return;
  std::filesystem::create_directories(options_.work_dir);
  const std::filesystem::path submitted = options_.work_dir / "slurm-jobs.txt";

  // Arrays of an earlier, killed campaign on this folder: cancelled and gone before any folder
  // they may still write to is made anew.
  {
    std::ifstream in(submitted);
    std::string id;
    while (in >> id) {
      if (!queued(id)) continue;
      capture({"scancel", id});
      for (int i = 0; i < 120 && queued(id); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(250));
      std::cerr << "shoal: cancelled Slurm job " << id << " of an earlier run of this campaign\n";
    }
  }

  // One task per job; the script maps the array index to the job.
  std::ostringstream script;
  script << "#!/bin/bash\n# shoal: one run per array task (ann_tuner/slurm_engine.hpp)\n"
         << "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (std::size_t t = 0; t < jobs.size(); ++t) {
    script << "  " << t << ") folder=" << shell_quote(std::filesystem::absolute(jobs[t].folder).string()) << "; set --";
    for (const std::string& a : jobs[t].argv) script << ' ' << shell_quote(a);
    script << " ;;\n";
  }
  script << "  *) echo \"no run for array task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n"
         << "\"$@\" > \"$folder/shoal-run.log\" 2>&1 < /dev/null\n"
         << "code=$?\n"
         << "echo \"$code\" > \"$folder/" << kSlurmExitFile << ".tmp\" && mv \"$folder/" << kSlurmExitFile
         << ".tmp\" \"$folder/" << kSlurmExitFile << "\"\n"
         << "exit \"$code\"\n";
  const std::filesystem::path script_file = options_.work_dir / ("array-" + std::to_string(++batch_) + ".sh");
  write_atomically(script_file, script.str());
  std::filesystem::permissions(script_file, std::filesystem::perms::owner_all);

  for (const RunJob& job : jobs) on_started(job);
  const CommandOutput sbatch = capture(
      {"sbatch", "--parsable", "--array=0-" + std::to_string(jobs.size() - 1) + "%" + std::to_string(options_.concurrency),
       "--job-name=" + options_.job_name, "--chdir=" + std::filesystem::current_path().string(),
       "--output=" + (std::filesystem::absolute(options_.work_dir) / "slurm-%A_%a.out").string(),
       script_file.string()});
  const std::string job_id = first_line(sbatch.text).substr(0, first_line(sbatch.text).find(';'));
  if (sbatch.exit_code != 0 || job_id.empty() || job_id.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("sbatch refused the runs' array: " + first_line(sbatch.text));
  }
  append_line(submitted, job_id + "\n", true);
  std::cerr << "shoal: Slurm job " << job_id << ": " << jobs.size() << " runs, " << options_.concurrency
            << " at once\n";

  std::map<std::size_t, const RunJob*> pending;  // array task -> job
  for (std::size_t t = 0; t < jobs.size(); ++t) pending[t] = &jobs[t];
  auto last_queue_check = std::chrono::steady_clock::now();
  while (!pending.empty()) {
    for (auto it = pending.begin(); it != pending.end();) {
      if (const auto code = exit_code_of(*it->second)) {
        on_finished(*it->second, (*code & 0xff) << 8);  // as waitpid reports an exit code
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
    if (pending.empty()) break;
    // A task that left the queue without its exit code was ended by Slurm (or its node).
    if (std::chrono::steady_clock::now() - last_queue_check >= std::chrono::seconds(2)) {
      last_queue_check = std::chrono::steady_clock::now();
      if (!queued(job_id)) {
        for (const auto& [task, job] : pending) {
          if (exit_code_of(*job)) continue;
          std::cerr << "shoal: Slurm task " << job_id << "_" << task << " ended without an exit code\n";
          on_finished(*job, SIGKILL);  // as waitpid reports a kill
        }
        std::erase_if(pending, [](const auto& entry) { return !exit_code_of(*entry.second); });
        continue;
      }
    }
    std::this_thread::sleep_for(options_.poll);
  }
}

}  // namespace shoal::ann_tuner
