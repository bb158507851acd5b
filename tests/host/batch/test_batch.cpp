// The batch's inputs, names and shards, and its records (manifest, markers,
// status lines): what makes shards, re-runs and requeued tasks agree.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "host/batch/batch_folder.hpp"
#include "host/batch/batch_inputs.hpp"
#include "host/batch/batch_merge.hpp"
#include "host/io/usage_error.hpp"

namespace vkm::host::batch {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vkmocap_batch_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void touch(const fs::path& p, const std::string& text = "x") {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::vector<std::string> names_of(std::vector<BatchInput> inputs) {
  name_inputs(inputs);
  std::vector<std::string> names;
  for (const BatchInput& in : inputs) names.push_back(in.name);
  return names;
}

TEST(BatchInputs, NamesAreStemsWithParentsWhereTheyCollide) {
  EXPECT_EQ(names_of({{"/d/a.mp4", ""}, {"/d/b.jpg", ""}}), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(names_of({{"/data/clip01/video.mp4", ""}, {"/data/clip02/video.mp4", ""}, {"/data/x.mp4", ""}}),
            (std::vector<std::string>{"clip01__video", "clip02__video", "x"}));
  // Deterministic whatever the order.
  EXPECT_EQ(names_of({{"/data/clip02/video.mp4", ""}, {"/data/clip01/video.mp4", ""}}),
            (std::vector<std::string>{"clip02__video", "clip01__video"}));
  // Same folder, same stem: no name tells them apart.
  EXPECT_THROW(names_of({{"/d/a.mp4", ""}, {"/d/a.avi", ""}}), io::UsageError);
  // The batch's own names.
  EXPECT_THROW(names_of({{"/d/_batch.mp4", ""}}), io::UsageError);
}

TEST(BatchInputs, AListFileRelativeToItsFolderWithCommentsAndBlankLines) {
  const fs::path dir = scratch("list");
  touch(dir / "lists" / "inputs.txt", "# clips\n\nclips/a.mp4\n  /abs/b.jpg  \nframes/\n");
  const std::vector<BatchInput> inputs = list_inputs((dir / "lists" / "inputs.txt").string());
  ASSERT_EQ(inputs.size(), 3u);
  EXPECT_EQ(inputs[0].path, (dir / "lists" / "clips" / "a.mp4").string());
  EXPECT_EQ(inputs[1].path, "/abs/b.jpg");
  EXPECT_EQ(inputs[2].name, "frames");
  touch(dir / "twice.txt", "a.mp4\n./a.mp4\n");
  EXPECT_THROW(list_inputs((dir / "twice.txt").string()), io::UsageError);
  touch(dir / "empty.txt", "# nothing\n");
  EXPECT_THROW(list_inputs((dir / "empty.txt").string()), io::UsageError);
  EXPECT_THROW(list_inputs((dir / "missing.txt").string()), io::UsageError);
}

TEST(BatchInputs, AFolderGivesItsMediaAndSubfoldersSorted) {
  const fs::path dir = scratch("folder");
  touch(dir / "b.MP4");
  touch(dir / "a.jpg");
  touch(dir / "README.txt");
  touch(dir / ".hidden.mp4");
  fs::create_directories(dir / "frames");
  const std::vector<BatchInput> inputs = list_inputs(dir.string());
  std::vector<std::string> names;
  for (const BatchInput& in : inputs) names.push_back(in.name);
  EXPECT_EQ(names, (std::vector<std::string>{"a", "b", "frames"}));
}

TEST(BatchInputs, ShardsSplitRoundRobinAndCoverEveryInputOnce) {
  EXPECT_THROW(parse_shard("3/3"), io::UsageError);
  EXPECT_THROW(parse_shard("-1/3"), io::UsageError);
  EXPECT_THROW(parse_shard("1"), io::UsageError);
  EXPECT_THROW(parse_shard("1/0"), io::UsageError);
  EXPECT_THROW(parse_shard("a/b"), io::UsageError);
  for (int n : {1, 2, 3, 7}) {
    std::vector<int> taken(20, 0);
    for (int k = 0; k < n; ++k) {
      const Shard shard = parse_shard(std::to_string(k) + "/" + std::to_string(n));
      int mine = 0;
      for (std::size_t i = 0; i < taken.size(); ++i)
        if (shard.takes(i)) ++taken[i], ++mine;
      EXPECT_LE(std::abs(mine - int(taken.size()) / n), 1);  // near-equal shares
    }
    for (int t : taken) EXPECT_EQ(t, 1);
  }
}

TEST(BatchFolder, TheManifestIsTheUnionOfRunsAndKeepsNames) {
  const fs::path out = scratch("manifest");
  const BatchFolder folder(out.string());
  folder.register_inputs({{"/d/a.mp4", "a"}, {"/d/b.mp4", "b"}});
  // A resubmission of one input keeps the rest and its name.
  const auto again = folder.register_inputs({{"/d/b.mp4", "other"}});
  EXPECT_EQ(again[0].name, "b");
  EXPECT_EQ(folder.manifest().size(), 2u);
  // Another input under a name already taken: a usage error.
  EXPECT_THROW(folder.register_inputs({{"/e/a.mp4", "a"}}), io::UsageError);
}

TEST(BatchFolder, AMarkerListsTheFilesAndCatchesChangedOnes) {
  const fs::path out = scratch("marker");
  const BatchFolder folder(out.string());
  folder.register_inputs({{"/d/a.mp4", "a"}});
  EXPECT_FALSE(folder.is_complete("a"));
  touch(out / "a" / "a_000000.json", "{}");
  touch(out / "a" / "overlay" / "a_000000.png", "png");
  RunRecord record{"/d/a.mp4", "a", "0/1", "done"};
  record.frames = 1;
  folder.mark_done(record);
  std::string why;
  EXPECT_TRUE(folder.is_complete("a", &why)) << why;
  touch(out / "a" / "overlay" / "a_000000.png", "pn");  // cut short: same name, other size
  EXPECT_FALSE(folder.is_complete("a", &why));
  EXPECT_NE(why.find("a_000000.png"), std::string::npos) << why;
  fs::remove(out / "a" / "a_000000.json");
  EXPECT_FALSE(folder.is_complete("a", &why));
  EXPECT_NE(why.find("missing"), std::string::npos) << why;
  folder.clear("a");
  EXPECT_FALSE(fs::exists(out / "a"));
  EXPECT_FALSE(folder.is_complete("a", &why));
  EXPECT_NE(why.find("no completion marker"), std::string::npos) << why;
}

TEST(BatchMerge, CountsCompleteFailedAndMissingInputsAndIgnoresCutLines) {
  const fs::path out = scratch("merge");
  const BatchFolder folder(out.string());
  folder.register_inputs({{"/d/a.mp4", "a"}, {"/d/b.mp4", "b"}, {"/d/c.mp4", "c"}, {"/d/d.mp4", "d"}});
  const Shard first = parse_shard("0/2"), second = parse_shard("1/2");
  touch(out / "a" / "a.json");
  RunRecord a{"/d/a.mp4", "a", "0/2", "done"};
  a.frames = 10, a.people = 2, a.seconds = 5, a.started = 100;
  folder.mark_done(a);
  folder.append_status(first, a);
  RunRecord b{"/d/b.mp4", "b", "1/2", "failed"};
  b.exit_status = 1, b.error = "/d/b.mp4: cannot open as an image or a video", b.seconds = 1, b.started = 100;
  folder.append_status(second, b);
  RunRecord c{"/d/c.mp4", "c", "0/2", "interrupted"};
  c.error = "signal 15", c.seconds = 2, c.started = 105;
  folder.append_status(first, c);
  // A line cut short by a node that died.
  std::ofstream(out / "_batch" / "logs" / "shard-1-of-2.jsonl", std::ios::app) << "{\"input\": \"/d/d";
  const MergeReport r = merge_batch(folder);
  EXPECT_EQ(r.inputs, 4);
  EXPECT_EQ(r.complete, 1);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.missing, 2);
  EXPECT_EQ(r.frames, 10);
  EXPECT_EQ(r.unreadable_lines, 1);
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.shards.size(), 2u);
  EXPECT_DOUBLE_EQ(r.shards[0].frames_per_second(), 10.0 / 7.0);
  std::set<std::string> incomplete;
  for (const auto& [input, why] : r.incomplete) incomplete.insert(input.name + ": " + why);
  EXPECT_EQ(incomplete, (std::set<std::string>{"b: /d/b.mp4: cannot open as an image or a video",
                                               "c: interrupted (signal 15) and not run again",
                                               "d: never run (its shard did not reach it)"}));
  std::ifstream failed(folder.failed_list_path());
  std::string text((std::istreambuf_iterator<char>(failed)), {});
  EXPECT_EQ(text, "/d/b.mp4\n/d/c.mp4\n/d/d.mp4\n");
}

}  // namespace
}  // namespace vkm::host::batch
