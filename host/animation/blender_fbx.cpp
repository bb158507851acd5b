#include "host/animation/blender_fbx.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "host/animation/glb_to_fbx_script.hpp"
#include "host/io/atomic_file.hpp"

extern char** environ;

namespace vkm::host::animation {
namespace {

// Runs `argv` with stdout and stderr into `log`; the exit status (-1: it could not start).
int spawn(const std::vector<std::string>& argv, const std::string& log) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&files, 1, 2);
  posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int started = posix_spawnp(&pid, args[0], &files, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  if (started != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string last_lines(const std::string& path, std::size_t n) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
    if (lines.size() > n) lines.pop_front();
  }
  std::ostringstream out;
  for (const std::string& l : lines) out << "\n  " << l;
  return out.str();
}

}  // namespace

const char* glb_to_fbx_script() { return kGlbToFbxScript; }

std::optional<std::string> find_blender() {
  const char* env = std::getenv("VKMOCAP_BLENDER");
  const std::string blender = env && *env ? env : "blender";
  const std::string log = (std::filesystem::temp_directory_path() / ("vkmocap_blender_" + std::to_string(getpid()) + ".log")).string();
  const int status = spawn({blender, "--version"}, log);
  std::filesystem::remove(log);
  if (status != 0) return std::nullopt;
  return blender;
}

void glb_to_fbx(const std::string& blender, const std::vector<FbxJob>& jobs, double fps, const std::string& log_path) {
  if (jobs.empty()) return;
  const std::string script = io::partial_path(log_path + ".py");
  {
    std::ofstream out(script);
    out << kGlbToFbxScript;
    if (!out.flush()) throw std::runtime_error(script + ": cannot write");
  }
  std::vector<std::string> argv = {blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script,
                                   "--", std::to_string(fps)};
  for (const FbxJob& j : jobs) argv.push_back(j.glb), argv.push_back(io::partial_path(j.fbx));
  const int status = spawn(argv, log_path);
  std::filesystem::remove(script);
  if (status != 0) {
    for (const FbxJob& j : jobs) std::filesystem::remove(io::partial_path(j.fbx));
    throw std::runtime_error("Blender (" + blender + ") failed to write the FBX (exit " + std::to_string(status) +
                             "; its log: " + log_path + "):" + last_lines(log_path, 8));
  }
  for (const FbxJob& j : jobs) {
    if (!std::filesystem::is_regular_file(io::partial_path(j.fbx)))
      throw std::runtime_error("Blender wrote no " + j.fbx + " (its log: " + log_path + ")");
    io::commit(j.fbx);
  }
  std::filesystem::remove(log_path);
}

}  // namespace vkm::host::animation
