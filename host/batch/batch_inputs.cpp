#include "host/batch/batch_inputs.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "host/io/usage_error.hpp"

namespace vkm::host::batch {
namespace {

namespace fs = std::filesystem;
using io::UsageError;

std::string lower_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

// The files a folder input takes: what FrameSource reads as images, and the
// usual video containers (anything else in a dataset folder, a README or a
// label file, is not an input).
bool is_media_file(const fs::path& p) {
  static const std::set<std::string> kExtensions = {".jpg", ".jpeg", ".png", ".bmp",  ".tif", ".tiff", ".webp",
                                                    ".mp4", ".avi",  ".mov", ".mkv",  ".webm", ".m4v", ".mpg",
                                                    ".mpeg", ".wmv", ".flv", ".ts",   ".3gp"};
  return kExtensions.count(lower_extension(p)) > 0;
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

// The name's components, last first: the stem, then the parent folders.
std::vector<std::string> name_parts(const std::string& path) {
  fs::path p = fs::path(path).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "dir/" -> "dir"
  std::vector<std::string> parts = {fs::is_directory(p) ? p.filename().string() : p.stem().string()};
  for (fs::path parent = p.parent_path(); !parent.empty() && parent != parent.root_path(); parent = parent.parent_path())
    parts.push_back(parent.filename().string());
  return parts;
}

std::string joined_name(const std::vector<std::string>& parts, std::size_t depth) {
  std::string name;
  for (std::size_t i = std::min(depth, parts.size()); i-- > 0;) name += (name.empty() ? "" : "__") + parts[i];
  return name;
}

}  // namespace

bool is_output_name(const std::string& name) {
  return !name.empty() && name[0] != '.' && name[0] != '_' && name.find_first_of("/\t\n\r") == std::string::npos &&
         name.find('\0') == std::string::npos;
}

std::vector<BatchInput> list_inputs(const std::string& inputs) {
  std::vector<BatchInput> result;
  std::error_code ec;
  if (fs::is_directory(inputs, ec)) {
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(inputs, ec)) {
      const std::string file = e.path().filename().string();
      if (file.empty() || file[0] == '.') continue;
      if (e.is_directory() || (e.is_regular_file() && is_media_file(e.path()))) entries.push_back(e.path());
    }
    if (ec) throw UsageError("--inputs " + inputs + ": cannot read the folder (" + ec.message() + ")");
    std::sort(entries.begin(), entries.end());
    for (const fs::path& p : entries) result.push_back({fs::absolute(p).lexically_normal().string(), ""});
    if (result.empty())
      throw UsageError("--inputs " + inputs + ": the folder holds no images, videos or folders of frames");
  } else {
    std::ifstream list(inputs);
    if (!list) throw UsageError("--inputs " + inputs + ": no such list file or folder");
    const fs::path base = fs::absolute(inputs).parent_path();
    std::string line;
    for (int number = 1; std::getline(list, line); ++number) {
      line = trim(line);
      if (line.empty() || line[0] == '#') continue;
      if (line.find('\t') != std::string::npos || line.find('\0') != std::string::npos)
        throw UsageError(inputs + ":" + std::to_string(number) + ": a tab or NUL in an input's path");
      const fs::path p = fs::path(line).is_absolute() ? fs::path(line) : base / line;
      result.push_back({p.lexically_normal().string(), ""});
    }
    if (result.empty()) throw UsageError("--inputs " + inputs + ": the list names no inputs");
  }
  std::set<std::string> seen;
  for (const BatchInput& in : result)
    if (!seen.insert(in.path).second) throw UsageError("--inputs " + inputs + ": " + in.path + " is listed twice");
  name_inputs(result);
  return result;
}

void name_inputs(std::vector<BatchInput>& inputs) {
  std::vector<std::vector<std::string>> parts;
  for (const BatchInput& in : inputs) parts.push_back(name_parts(in.path));
  std::vector<std::size_t> depth(inputs.size(), 1);
  // Deepen every name of a colliding group by one folder until none collide.
  while (true) {
    std::map<std::string, std::vector<std::size_t>> by_name;
    for (std::size_t i = 0; i < inputs.size(); ++i) by_name[joined_name(parts[i], depth[i])].push_back(i);
    bool collided = false;
    for (const auto& [name, members] : by_name) {
      if (members.size() < 2) continue;
      collided = true;
      bool deepened = false;
      for (std::size_t i : members)
        if (depth[i] < parts[i].size()) ++depth[i], deepened = true;
      if (!deepened)
        throw UsageError(inputs[members[0]].path + " and " + inputs[members[1]].path +
                         " would share the output folder '" + name + "': rename one of them");
    }
    if (!collided) break;
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    inputs[i].name = joined_name(parts[i], depth[i]);
    if (!is_output_name(inputs[i].name))
      throw UsageError(inputs[i].path + ": its output folder would be '" + inputs[i].name +
                       "' (names starting with '_' or '.' are the batch's own)");
  }
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos)
      throw UsageError("--shard " + text + ": give K/N, the 0-based task K of N (e.g. 0/4)");
    return std::stoi(s);
  };
  if (slash == std::string::npos) number("");
  Shard shard{number(text.substr(0, slash)), number(text.substr(slash + 1))};
  if (shard.count < 1 || shard.index >= shard.count)
    throw UsageError("--shard " + text + ": K must be at least 0 and less than N (K/N, K 0-based)");
  return shard;
}

}  // namespace vkm::host::batch
