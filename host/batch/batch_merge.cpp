#include "host/batch/batch_merge.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

namespace vkm::host::batch {
namespace {

using nlohmann::json;

void write_file(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial";
  {
    std::ofstream f(partial, std::ios::trunc);
    f << text;
    f.close();
    if (!f) throw std::runtime_error(partial + ": cannot write");
  }
  std::filesystem::rename(partial, path);
}

}  // namespace

MergeReport merge_batch(const BatchFolder& folder) {
  MergeReport report;
  const std::vector<BatchInput> inputs = folder.manifest();
  const std::vector<RunRecord> records = folder.read_status(&report.unreadable_lines);
  std::map<std::string, const RunRecord*> last_attempt, last_done;
  std::map<std::string, int> done_count;
  std::map<std::string, ShardStats> shards;
  for (const RunRecord& r : records) {
    ShardStats& s = shards[r.shard];
    s.shard = r.shard;
    if (r.status == "skipped") continue;  // no work done: a re-run found it complete
    last_attempt[r.name] = &r;
    if (r.status == "done") ++s.done, ++done_count[r.name], last_done[r.name] = &r;
    if (r.status == "failed") ++s.failed;
    if (r.status == "interrupted") ++s.interrupted;
    s.frames += r.status == "done" ? r.frames : 0;
    s.seconds += r.seconds;
    s.first_start = s.first_start == 0 ? r.started : std::min(s.first_start, r.started);
    s.last_end = std::max(s.last_end, r.started + r.seconds);
  }
  report.inputs = int(inputs.size());
  json failed_inputs = json::array();
  std::string failed_list;
  for (const BatchInput& in : inputs) {
    std::string why;
    const std::string status_name = json_text(in.name);
    if (folder.is_complete(in.name, &why)) {
      ++report.complete;
      if (auto d = last_done.find(status_name); d != last_done.end()) {
        report.frames += d->second->frames;
        report.people += d->second->people;
      }
      if (done_count[status_name] > 1) ++report.done_more_than_once;
      continue;
    }
    auto attempt = last_attempt.find(status_name);
    if (attempt != last_attempt.end() && attempt->second->status == "failed") {
      ++report.failed;
      why = attempt->second->error.empty() ? "exit status " + std::to_string(attempt->second->exit_status)
                                           : attempt->second->error;
    } else {
      ++report.missing;
      if (attempt != last_attempt.end() && attempt->second->status == "interrupted")
        why = "interrupted (" + attempt->second->error + ") and not run again";
      else if (attempt == last_attempt.end())
        why = "never run (its shard did not reach it)";
    }
    report.incomplete.push_back({in, why});
    failed_inputs.push_back({{"input", in.path}, {"name", in.name}, {"why", why}});
    failed_list += in.path + "\n";
  }
  json shard_json = json::array();
  for (auto& [label, s] : shards) {
    report.shards.push_back(s);
    shard_json.push_back({{"shard", s.shard},
                          {"done", s.done},
                          {"failed", s.failed},
                          {"interrupted", s.interrupted},
                          {"frames", s.frames},
                          {"seconds", s.seconds},
                          {"frames_per_second", s.frames_per_second()},
                          {"wall_seconds", s.last_end - s.first_start}});
  }
  const json summary = {{"inputs", report.inputs},
                        {"complete", report.complete},
                        {"failed", report.failed},
                        {"missing", report.missing},
                        {"done_more_than_once", report.done_more_than_once},
                        {"unreadable_status_lines", report.unreadable_lines},
                        {"frames", report.frames},
                        {"people", report.people},
                        {"shards", shard_json},
                        {"incomplete", failed_inputs}};
  write_file(folder.summary_path(), summary.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
  write_file(folder.failed_list_path(), failed_list);
  return report;
}

}  // namespace vkm::host::batch
