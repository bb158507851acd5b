// `vkmocap batch`: a collection of inputs (a list file or a folder), each
// into its own output folder with exactly what `vkmocap run` writes there;
// one shard of N per process (a job array's task), resumable; `--merge`
// checks and summarises the whole batch afterwards.
//
// Each input runs as a child `vkmocap run` (this same executable): an input
// that crashes its decoder or the driver fails alone, and its output folder
// is `run`'s own. The batch's records live in OUT/_batch/ (batch_folder.hpp).

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <thread>

#include "host/batch/batch_folder.hpp"
#include "host/batch/batch_inputs.hpp"
#include "host/batch/batch_merge.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/interrupt.hpp"
#include "host/io/usage_error.hpp"

extern char** environ;

namespace vkm::cli {
namespace {

namespace fs = std::filesystem;
using host::batch::BatchFolder;
using host::batch::BatchInput;
using host::batch::RunRecord;
using host::batch::Shard;

struct BatchArgs {
  std::string inputs, out, shard = "0/1";
  bool merge = false;
  std::vector<std::string> run_options;  // passed to every `vkmocap run`
};

// The run options must be ones `vkmocap run` takes: checked once here, by
// run's own parser, rather than failing every input.
void check_run_options(const std::vector<std::string>& options) {
  for (const std::string& o : options)
    for (const char* own : {"--input", "--out", "--summary"})
      if (o == own || o.rfind(std::string(own) + "=", 0) == 0)
        throw host::io::UsageError(std::string(own) + " is the batch's to set for each input; leave it out");
  CLI::App app;
  GlobalOptions global;
  const Command run = add_run_command(app, global);
  std::vector<std::string> args = {"run", "--input", "-", "--out", "-"};
  args.insert(args.end(), options.begin(), options.end());
  std::reverse(args.begin(), args.end());  // CLI11 takes a vector last-first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    throw host::io::UsageError(std::string("a run option: ") + e.what());
  }
}

std::string self_executable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error(std::string("cannot find this executable (/proc/self/exe): ") + ec.message());
  return self.string();
}

std::string host_name() {
  char name[256] = {};
  return ::gethostname(name, sizeof name - 1) == 0 ? name : "";
}

// Slurm's <array job>_<task> (or the job id), for finding a task's own log.
std::string slurm_job() {
  const char* array = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (array && task) return std::string(array) + "_" + task;
  const char* job = std::getenv("SLURM_JOB_ID");
  return job ? job : "";
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The last error line `run` printed in this attempt (its log from `offset`).
std::string last_error(const std::string& log, std::uintmax_t offset) {
  std::ifstream f(log);
  f.seekg(std::streamoff(offset));
  std::string line, error;
  const std::string prefix = "vkmocap: error: ";
  while (std::getline(f, line)) {
    if (const auto cr = line.rfind('\r'); cr != std::string::npos) line = line.substr(cr + 1);  // progress bars
    if (const auto at = line.find(prefix); at != std::string::npos) error = line.substr(at + prefix.size());
    else if (line.find("vkmocap: interrupted") != std::string::npos) error = line.substr(line.find("interrupted"));
  }
  return error;
}

// Runs `vkmocap run` on one input, its output appended to its log; a signal
// to the batch is passed on, so the run closes its files and stops.
int run_child(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&files, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, args[0], &files, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  if (spawned != 0) throw std::runtime_error(argv[0] + ": cannot start (" + std::strerror(spawned) + ")");
  bool passed_on = false;
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) throw std::runtime_error(std::string("waiting for a run: ") + std::strerror(errno));
    if (InterruptGuard::received() && !passed_on) ::kill(pid, SIGTERM), passed_on = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

int run_shard(const GlobalOptions& global, const BatchArgs& a) {
  const Shard shard = host::batch::parse_shard(a.shard);
  check_run_options(a.run_options);
  std::vector<BatchInput> inputs = host::batch::list_inputs(a.inputs);
  const BatchFolder folder(a.out);
  inputs = folder.register_inputs(inputs);
  std::vector<std::string> prefix = {self_executable()};
  if (global.device) prefix.insert(prefix.end(), {"--device", std::to_string(*global.device)});
  if (global.validation) prefix.push_back("--validation");
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < inputs.size(); ++i)
    if (shard.takes(i)) mine.push_back(i);
  std::cout << "batch: shard " << shard.label() << ": " << mine.size() << " of " << inputs.size() << " input(s) into "
            << a.out << "\n"
            << std::flush;
  InterruptGuard interrupt;
  int done = 0, failed = 0, skipped = 0;
  for (std::size_t k = 0; k < mine.size() && !InterruptGuard::received(); ++k) {
    const BatchInput& in = inputs[mine[k]];
    RunRecord record{in.path, in.name, shard.label()};
    record.host = host_name();
    record.job = slurm_job();
    record.started = unix_now();
    std::cout << "batch: [" << k + 1 << "/" << mine.size() << "] " << in.name << ": " << std::flush;
    if (folder.is_complete(in.name)) {
      record.status = "skipped";
      folder.append_status(shard, record);
      std::cout << "complete already, skipped\n";
      ++skipped;
      continue;
    }
    // Whatever an earlier attempt left is removed: an input starts from scratch.
    folder.clear(in.name);
    const std::string log = folder.log_path(in.name), run_summary = folder.run_summary_path(in.name);
    std::error_code ec;
    fs::remove(run_summary, ec);
    const std::uintmax_t offset = fs::exists(log) ? fs::file_size(log) : 0;
    {
      std::ofstream header(log, std::ios::app);
      header << "=== vkmocap batch: shard " << shard.label() << " on " << record.host
             << (record.job.empty() ? "" : ", job " + record.job) << ": " << in.path << "\n";
    }
    std::vector<std::string> argv = prefix;
    argv.insert(argv.end(), {"run", "--input", in.path, "--out", folder.output_dir(in.name), "--summary", run_summary});
    argv.insert(argv.end(), a.run_options.begin(), a.run_options.end());
    const auto start = std::chrono::steady_clock::now();
    record.exit_status = run_child(argv, log);
    record.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (std::ifstream s(run_summary); s) {
      try {
        const nlohmann::json j = nlohmann::json::parse(s);
        record.frames = j.at("frames").get<int>();
        record.people = j.at("people").get<int>();
      } catch (const nlohmann::json::exception&) {
      }
    }
    record.error = last_error(log, offset);
    if (record.exit_status == kOk) {
      record.status = "done";
      folder.mark_done(record);  // after every file of the run: the marker is the last thing written
      ++done;
      std::cout << "done, " << record.frames << " frame(s), " << record.people << " people, " << std::fixed
                << std::setprecision(1) << record.seconds << " s\n";
    } else if (InterruptGuard::received()) {
      record.status = "interrupted";
      if (record.error.empty()) record.error = "signal " + std::to_string(InterruptGuard::received());
      std::cout << "interrupted; it starts again from scratch on the next run\n";
    } else {
      record.status = "failed";
      if (record.error.empty()) record.error = "exit status " + std::to_string(record.exit_status);
      folder.clear(in.name);  // nothing of a failed input is left as if it were an output
      ++failed;
      std::cout << "FAILED (exit " << record.exit_status << "): " << record.error << "\n";
    }
    folder.append_status(shard, record);
    // A usage error that does not name the input (a missing checkpoint, say)
    // is the command line's, and would fail every input the same way.
    if (record.status == "failed" && record.exit_status == kUsageError && record.error.find(in.path) == std::string::npos) {
      std::cerr << "vkmocap: error: the run options: " << record.error << "\n";
      return kUsageError;
    }
  }
  std::cout << "batch: shard " << shard.label() << ": " << done << " done, " << skipped << " already complete, "
            << failed << " failed; status lines in " << (fs::path(a.out) / "_batch" / "logs").string() << "\n";
  if (InterruptGuard::received()) {
    std::cerr << "vkmocap: interrupted (signal " << InterruptGuard::received()
              << "); finished inputs are kept, the one cut short starts again on the next run\n";
    return InterruptGuard::exit_code();
  }
  return failed ? kRuntimeError : kOk;
}

int merge(const BatchArgs& a) {
  if (!fs::is_directory(fs::path(a.out) / "_batch"))
    throw host::io::UsageError("--out " + a.out + ": not a batch's output folder (no _batch/ in it)");
  const BatchFolder folder(a.out);
  const host::batch::MergeReport r = host::batch::merge_batch(folder);
  std::cout << "batch: " << r.complete << " of " << r.inputs << " input(s) complete, " << r.failed << " failed, "
            << r.missing << " missing; " << r.frames << " frame(s), " << r.people << " people\n";
  for (const host::batch::ShardStats& s : r.shards)
    std::cout << "  shard " << s.shard << ": " << s.done << " done, " << s.failed << " failed, " << s.interrupted
              << " interrupted; " << s.frames << " frame(s) in " << std::fixed << std::setprecision(1) << s.seconds
              << " s, " << std::setprecision(2) << s.frames_per_second() << " frames/s\n";
  for (const auto& [input, why] : r.incomplete) std::cout << "  incomplete: " << input.path << ": " << why << "\n";
  if (r.done_more_than_once)
    std::cout << "  note: " << r.done_more_than_once << " input(s) were completed more than once (overlapping shards?)\n";
  if (r.unreadable_lines) std::cout << "  note: " << r.unreadable_lines << " status line(s) cut short were ignored\n";
  std::cout << "summary: " << folder.summary_path() << "\n";
  if (!r.ok()) {
    std::cout << "to run the " << r.incomplete.size() << " incomplete input(s) again: vkmocap batch --inputs "
              << folder.failed_list_path() << " --out " << a.out << " [the same run options]\n";
    return kRuntimeError;
  }
  return kOk;
}

}  // namespace

Command add_batch_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand(
      "batch", "a collection of inputs (list file or folder), each into OUT/<name>/ as `run` writes it; "
               "sharded for job arrays (--shard K/N), resumable; --merge to check and summarise. Options after "
               "the batch's own go to every `vkmocap run`");
  auto a = std::make_shared<BatchArgs>();
  sub->add_option("--inputs", a->inputs,
                  "a list file (one image, folder of frames or video per line; relative to the list's folder) or a "
                  "folder (its images, videos and subfolders)");
  sub->add_option("--out", a->out, "the batch's output folder: OUT/<name>/ per input, OUT/_batch/ for its records")
      ->required();
  sub->add_option("--shard", a->shard,
                  "K/N: this task is shard K (0-based) of N; e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT")
      ->default_str("0/1");
  sub->add_flag("--merge", a->merge, "check that every input is complete; write _batch/summary.json and failed.txt");
  sub->allow_extras();
  return {sub, [&global, a, sub]() {
            a->run_options = sub->remaining();
            if (a->merge) {
              if (!a->inputs.empty() || !a->run_options.empty())
                throw host::io::UsageError("--merge takes only --out");
              return merge(*a);
            }
            if (a->inputs.empty()) throw host::io::UsageError("batch needs --inputs (or --merge)");
            return run_shard(global, *a);
          }};
}

}  // namespace vkm::cli
