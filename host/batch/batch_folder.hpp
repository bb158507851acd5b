#pragma once
// The records a batch keeps beside its outputs, in OUT/_batch/, so that any
// number of shards, re-runs and requeued tasks agree on what is done:
//   manifest.tsv            every input given to this --out: name <TAB> path
//                           (the union over runs, so a resubmission of the
//                           failed inputs alone keeps the rest in view)
//   done/<name>.json        the completion marker of OUT/<name>/: written
//                           atomically after all of the input's files, and
//                           listing them with their sizes
//   logs/<name>.log         what `vkmocap run` printed, every attempt
//   logs/shard-K-of-N.jsonl one status line per input and attempt
//   summary.json, failed.txt  written by `vkmocap batch --merge`
#include <optional>
#include <string>
#include <vector>

#include "host/batch/batch_inputs.hpp"

namespace vkm::host::batch {

// A name or path as the batch's JSON records hold it: bytes that are not
// UTF-8 (Linux file names may have any) become U+FFFD.
std::string json_text(const std::string& text);

// One attempt at one input, as its status line holds it.
struct RunRecord {
  std::string input, name, shard;
  std::string status;  // done, failed, interrupted or skipped (already done)
  int exit_status = 0, frames = 0, people = 0;
  double seconds = 0, started = 0;  // started: Unix time
  std::string error, host, job;     // job: Slurm's <array job>_<task> where it ran under Slurm
};

class BatchFolder {
 public:
  // Creates OUT/_batch/ (UsageError when --out cannot be used).
  explicit BatchFolder(std::string out);

  // Adds the inputs to the manifest, under a lock (array tasks start
  // together). An input already there keeps its name; a name the manifest
  // gives to another path is a UsageError. Returns the inputs as named.
  std::vector<BatchInput> register_inputs(std::vector<BatchInput> inputs) const;
  std::vector<BatchInput> manifest() const;

  std::string output_dir(const std::string& name) const;
  std::string log_path(const std::string& name) const;
  std::string run_summary_path(const std::string& name) const;
  std::string summary_path() const;
  std::string failed_list_path() const;

  // Whether OUT/<name>/ is complete: its marker is there and every file it
  // lists has the size it lists. `why` gets the reason when it is not.
  bool is_complete(const std::string& name, std::string* why = nullptr) const;
  // Writes the marker for OUT/<name>/ after syncing its files to disk.
  void mark_done(const RunRecord& record) const;
  // Removes an input's outputs and marker (before it is started again).
  void clear(const std::string& name) const;

  void append_status(const Shard& shard, const RunRecord& record) const;
  // Every shard's status lines, in file order; `unreadable` counts lines that
  // are not records (a line cut short by a node that died).
  std::vector<RunRecord> read_status(int* unreadable = nullptr) const;

 private:
  std::string out_, dir_;
};

}  // namespace vkm::host::batch
