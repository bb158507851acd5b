#pragma once
// `vkmocap batch --merge`: after every shard has run, checks that each input
// of the manifest has complete outputs and writes the batch's summary
// (_batch/summary.json) and the inputs to resubmit (_batch/failed.txt, one
// path per line: a list `vkmocap batch --inputs` takes).
#include <string>
#include <utility>
#include <vector>

#include "host/batch/batch_folder.hpp"

namespace vkm::host::batch {

struct ShardStats {
  std::string shard;  // "K/N"
  int done = 0, failed = 0, interrupted = 0;
  long long frames = 0;
  double seconds = 0;            // summed over its runs (each `vkmocap run`, start-up included)
  double first_start = 0, last_end = 0;  // Unix times: the shard's wall-clock span
  double frames_per_second() const { return seconds > 0 ? frames / seconds : 0; }
};

struct MergeReport {
  int inputs = 0, complete = 0, failed = 0, missing = 0;
  int done_more_than_once = 0;  // inputs with two completed runs (overlapping shards)
  int unreadable_lines = 0;     // status lines cut short
  long long frames = 0, people = 0;
  std::vector<ShardStats> shards;
  // The inputs that are not complete, each with why: its run's error, or what is missing.
  std::vector<std::pair<BatchInput, std::string>> incomplete;
  bool ok() const { return complete == inputs; }
};

// Reads the manifest, markers and status lines; writes summary.json and failed.txt.
MergeReport merge_batch(const BatchFolder& folder);

}  // namespace vkm::host::batch
