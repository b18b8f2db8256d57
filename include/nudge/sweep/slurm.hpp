#pragma once
// A sweep on a Slurm cluster: one job array, each task runs one shard of the studies into its
// own journal on the shared sweep folder (docs/sweep.md). The clients (sbatch, squeue) must be
// on PATH and find the cluster (SLURM_CONF or the system slurm.conf).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "nudge/sweep/run.hpp"

namespace nudge::sweep {

struct SlurmOptions {
  std::string partition;             // --partition (empty: the cluster's default)
  std::string time;                  // --time per task (empty: the partition's default)
  int cpus_per_task = 1;             // --cpus-per-task; each task runs that many studies at once
  std::vector<std::string> sbatch_args;  // further sbatch options, verbatim
  std::filesystem::path nudge;       // the executable the tasks run (absolute; default: this one)
};

// Tasks for a sweep of `studies` studies when --tasks is not given: about 25 studies a task
// (the scheduler starts tasks about once a second, so tiny tasks waste it), at most 1000.
int default_tasks(long studies);

struct Submission {
  std::string job_id;
  std::string array;  // "0-7" or "1,3"
};

// Writes DIR/slurm/sweep.sbatch and submits it with sbatch --array (every shard, or the listed
// ones), recording the job in DIR/slurm/jobs.json. Throws std::runtime_error with sbatch's own
// message when it cannot submit (no sbatch, no controller): then nothing was submitted.
Submission submit(const Folder& f, const SlurmOptions& o, const std::vector<int>& shards = {});

// State of the folder's array tasks that Slurm still knows (PENDING, RUNNING, ...), by shard.
// Empty when none; `error` gets squeue's message when it could not be asked.
std::map<int, std::string> queued_tasks(const Folder& f, std::string* error);

// A command's exit status and output (stdout, stderr), killed after timeout_s.
struct CommandResult {
  int status = -1;  // exit code; -1 when it could not run or was killed
  std::string out, err;
};
CommandResult run_command(const std::vector<std::string>& argv, double timeout_s);

}  // namespace nudge::sweep
