#include "host/batch/batch_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <climits>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "host/io/usage_error.hpp"

namespace vkm::host::batch {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// An exclusive flock(2) on a file, held for the object's lifetime.
class FileLock {
 public:
  explicit FileLock(const std::string& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0) {
      if (fd_ >= 0) ::close(fd_);
      throw std::runtime_error(path + ": cannot lock the batch's manifest");
    }
  }
  ~FileLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Writes `text` to path.partial, syncs it and renames it over path: readers
// see the old file or the new one, never half of one.
void write_atomically(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial." + std::to_string(::getpid());
  {
    std::ofstream f(partial, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) throw std::runtime_error(partial + ": cannot write");
  }
  sync_file(partial);
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot finish writing (" + ec.message() + ")");
}

std::vector<BatchInput> parse_manifest(const std::string& path) {
  std::vector<BatchInput> inputs;
  std::ifstream f(path);
  std::string line;
  for (int number = 1; std::getline(f, line); ++number) {
    if (line.empty()) continue;
    const auto tab = line.find('\t');
    if (tab == std::string::npos || tab == 0 || tab + 1 == line.size())
      throw std::runtime_error(path + ":" + std::to_string(number) + ": not a 'name<TAB>path' line");
    BatchInput in{line.substr(tab + 1), line.substr(0, tab)};
    if (!is_output_name(in.name))
      throw std::runtime_error(path + ":" + std::to_string(number) + ": '" + in.name + "' is not an output folder name");
    inputs.push_back(in);
  }
  return inputs;
}

json to_json(const RunRecord& r) {
  json j = {{"input", r.input}, {"name", r.name},       {"shard", r.shard},     {"status", r.status},
            {"exit_status", r.exit_status}, {"frames", r.frames}, {"people", r.people}, {"seconds", r.seconds},
            {"started", r.started}, {"error", r.error},   {"host", r.host}};
  if (!r.job.empty()) j["job"] = r.job;
  return j;
}

// Field readers that refuse what the writer never writes (a number out of
// range, a string where a number goes) with json's own exception type.
int int_field(const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_number_integer() || v.get<long long>() < INT32_MIN || v.get<long long>() > INT32_MAX)
    throw json::type_error::create(302, std::string(key) + " is not a 32-bit integer", &j);
  return int(v.get<long long>());
}

double number_field(const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_number()) throw json::type_error::create(302, std::string(key) + " is not a number", &j);
  return v.get<double>();
}

RunRecord from_json(const json& j) {
  RunRecord r;
  r.input = j.at("input").get<std::string>();
  r.name = j.at("name").get<std::string>();
  r.shard = j.at("shard").get<std::string>();
  r.status = j.at("status").get<std::string>();
  r.exit_status = int_field(j, "exit_status");
  r.frames = int_field(j, "frames");
  r.people = int_field(j, "people");
  r.seconds = number_field(j, "seconds");
  r.started = number_field(j, "started");
  r.error = j.at("error").get<std::string>();
  r.host = j.contains("host") ? j.at("host").get<std::string>() : "";
  r.job = j.contains("job") ? j.at("job").get<std::string>() : "";
  return r;
}

}  // namespace

std::string json_text(const std::string& text) {
  return json::parse(json(text).dump(-1, ' ', false, json::error_handler_t::replace)).get<std::string>();
}

BatchFolder::BatchFolder(std::string out) : out_(std::move(out)), dir_((fs::path(out_) / "_batch").string()) {
  io::make_output_folder(out_);
  std::error_code ec;
  for (const char* sub : {"done", "logs"}) fs::create_directories(fs::path(dir_) / sub, ec);
  if (ec) throw io::UsageError("--out " + out_ + ": cannot create " + dir_ + " (" + ec.message() + ")");
}

std::vector<BatchInput> BatchFolder::register_inputs(std::vector<BatchInput> inputs) const {
  const std::string path = (fs::path(dir_) / "manifest.tsv").string();
  FileLock lock((fs::path(dir_) / "manifest.lock").string());
  std::vector<BatchInput> manifest = fs::exists(path) ? parse_manifest(path) : std::vector<BatchInput>{};
  std::map<std::string, std::string> name_of, path_of;
  for (const BatchInput& in : manifest) name_of[in.path] = in.name, path_of[in.name] = in.path;
  bool added = false;
  for (BatchInput& in : inputs) {
    if (auto known = name_of.find(in.path); known != name_of.end()) {
      in.name = known->second;
      continue;
    }
    if (auto taken = path_of.find(in.name); taken != path_of.end())
      throw io::UsageError(in.path + ": its output folder " + output_dir(in.name) + " already belongs to " +
                           taken->second + " (an earlier batch into this --out); use another --out");
    name_of[in.path] = in.name, path_of[in.name] = in.path;
    manifest.push_back(in);
    added = true;
  }
  if (added) {
    std::string text;
    for (const BatchInput& in : manifest) text += in.name + "\t" + in.path + "\n";
    write_atomically(path, text);
  }
  return inputs;
}

std::vector<BatchInput> BatchFolder::manifest() const {
  const std::string path = (fs::path(dir_) / "manifest.tsv").string();
  if (!fs::exists(path))
    throw std::runtime_error(out_ + ": not a batch's output folder (no " + path + "; run `vkmocap batch` into it first)");
  return parse_manifest(path);
}

std::string BatchFolder::output_dir(const std::string& name) const { return (fs::path(out_) / name).string(); }
std::string BatchFolder::log_path(const std::string& name) const { return (fs::path(dir_) / "logs" / (name + ".log")).string(); }
std::string BatchFolder::run_summary_path(const std::string& name) const {
  return (fs::path(dir_) / "logs" / (name + ".run.json")).string();
}
std::string BatchFolder::summary_path() const { return (fs::path(dir_) / "summary.json").string(); }
std::string BatchFolder::failed_list_path() const { return (fs::path(dir_) / "failed.txt").string(); }

bool BatchFolder::is_complete(const std::string& name, std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  const fs::path marker = fs::path(dir_) / "done" / (name + ".json");
  std::ifstream f(marker);
  if (!f) return fail("not finished (no completion marker)");
  // The folder's files as the marker writes their paths (JSON text), with their sizes.
  std::map<std::string, std::uintmax_t> on_disk;
  std::error_code ec;
  const fs::path root = output_dir(name);
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file(ec)) on_disk[json_text(fs::relative(it->path(), root, ec).string())] = it->file_size(ec);
  try {
    const json j = json::parse(f);
    for (const json& file : j.at("files")) {
      const std::string path = file.at("path").get<std::string>();
      const auto found = on_disk.find(path);
      if (found == on_disk.end()) return fail((root / path).string() + ": missing");
      if (!file.at("size").is_number_unsigned() || found->second != file.at("size").get<std::uintmax_t>())
        return fail((root / path).string() + ": not the size it was written with");
    }
  } catch (const json::exception& e) {
    return fail(marker.string() + ": unreadable marker (" + e.what() + ")");
  }
  return true;
}

void BatchFolder::mark_done(const RunRecord& record) const {
  json files = json::array();
  const fs::path root = output_dir(record.name);
  std::vector<fs::path> paths;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  for (const fs::path& p : paths) {
    sync_file(p.string());
    files.push_back({{"path", json_text(fs::relative(p, root).string())}, {"size", fs::file_size(p)}});
  }
  json marker = to_json(record);
  marker["files"] = files;
  write_atomically((fs::path(dir_) / "done" / (record.name + ".json")).string(), marker.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
}

void BatchFolder::clear(const std::string& name) const {
  std::error_code ec;
  fs::remove(fs::path(dir_) / "done" / (name + ".json"), ec);
  fs::remove_all(output_dir(name), ec);
  if (ec) throw std::runtime_error(output_dir(name) + ": cannot remove the earlier attempt (" + ec.message() + ")");
}

void BatchFolder::append_status(const Shard& shard, const RunRecord& record) const {
  const std::string path =
      (fs::path(dir_) / "logs" / ("shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".jsonl"))
          .string();
  // One write(2) of the whole line with O_APPEND: a line is never interleaved.
  // Paths that are not UTF-8 (Linux allows any bytes) are written with U+FFFD
  // in place of the bad bytes: JSON holds text only.
  const std::string line = to_json(record).dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0 || ::write(fd, line.data(), line.size()) != ssize_t(line.size()) || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error(path + ": cannot append the status line");
  }
  ::close(fd);
}

std::vector<RunRecord> BatchFolder::read_status(int* unreadable) const {
  std::vector<fs::path> logs;
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "logs"))
    if (e.path().extension() == ".jsonl") logs.push_back(e.path());
  std::sort(logs.begin(), logs.end());
  std::vector<RunRecord> records;
  int bad = 0;
  for (const fs::path& p : logs) {
    std::ifstream f(p);
    std::string line;
    while (std::getline(f, line)) {
      if (line.empty()) continue;
      try {
        records.push_back(from_json(json::parse(line)));
      } catch (const json::exception&) {
        ++bad;
      }
    }
  }
  if (unreadable) *unreadable = bad;
  return records;
}

}  // namespace vkm::host::batch
