#pragma once
// What `vkmocap batch` works through: the inputs of a list file or a folder,
// each with the name of its own output folder, and which of them a shard
// (one task of a job array) takes.
#include <string>
#include <vector>

namespace vkm::host::batch {

struct BatchInput {
  std::string path;  // absolute, as `vkmocap run --input` takes it
  std::string name;  // its output folder under --out (unique within the batch)
};

// LIST.txt: one input per line (an image, a folder of frames or a video);
// blank lines and lines starting with '#' are skipped, relative paths are
// relative to the list's folder. DIR: its images, videos and subfolders
// (folders of frames), sorted by name; hidden entries and other files are
// left out. Throws UsageError naming the list or folder when it cannot be
// read, holds no inputs, or names an input twice.
std::vector<BatchInput> list_inputs(const std::string& inputs);

// Output names: each input's file stem (a folder's own name); where stems
// collide, the parent folders' names are prepended ("clip01__video",
// "clip02__video") until they differ. Deterministic for a set of paths,
// whatever their order. Throws UsageError when two inputs cannot be told apart
// (a.mp4 and a.avi in one folder).
void name_inputs(std::vector<BatchInput>& inputs);

// A name an input's output folder may have: one path component, not empty,
// not starting with '.' or '_' (the batch's own), no tab or newline.
bool is_output_name(const std::string& name);

// One task of N: the inputs at positions K, K+N, K+2N, ... of the list
// (round robin, so every shard gets a near-equal share and the same list
// always splits the same way). K is 0-based, as SLURM_ARRAY_TASK_ID of an
// array --array=0-(N-1) and Kubernetes' JOB_COMPLETION_INDEX are.
struct Shard {
  int index = 0, count = 1;
  bool takes(std::size_t position) const { return int(position % std::size_t(count)) == index; }
  std::string label() const { return std::to_string(index) + "/" + std::to_string(count); }
};
// "K/N" with 0 <= K < N; UsageError otherwise.
Shard parse_shard(const std::string& text);

}  // namespace vkm::host::batch
