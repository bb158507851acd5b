// The batch's readers on whatever a disk, a user or a dying node leaves: the
// first byte picks the file the rest becomes, in a scratch batch folder:
// 0 the --inputs list, 1 the manifest, 2 a shard's status lines, 3 an
// input's completion marker; then the merge reads it all (and writes its
// summary into the scratch folder only).
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "host/batch/batch_folder.hpp"
#include "host/batch/batch_inputs.hpp"
#include "host/batch/batch_merge.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int which = data[0] % 4;
  const std::string text = vkm::fuzz::bytes_of(data + 1, size - 1);
  static const fs::path root = fs::path(vkm::fuzz::scratch_path("_batch_out"));
  std::error_code ec;
  fs::remove_all(root, ec);
  try {
    const vkm::host::batch::BatchFolder folder(root.string());
    if (which == 0) {
      const fs::path list = root / "list.txt";
      std::ofstream(list, std::ios::binary) << text;
      vkm::host::batch::list_inputs(list.string());
      return 0;
    }
    // A small valid batch to start from.
    folder.register_inputs({{"/d/a.mp4", "a"}, {"/d/b.jpg", "b"}});
    const char* target = which == 1 ? "manifest.tsv" : which == 2 ? "logs/shard-0-of-1.jsonl" : "done/a.json";
    std::ofstream(root / "_batch" / target, std::ios::binary | std::ios::trunc) << text;
    folder.is_complete("a");
    vkm::host::batch::merge_batch(folder);
  } catch (const std::runtime_error&) {  // UsageError, filesystem errors and the readers' messages
  }
  return 0;
}
