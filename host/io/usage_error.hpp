#pragma once
// An input or output the command line names that cannot be used as asked (a
// frame range past the end, an output folder that is a file): the CLI
// reports it as a usage error (exit 2), not a runtime one.
#include <stdexcept>
#include <string>

namespace vkm::host::io {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Creates the output folder; a UsageError naming it when it is a file or cannot be made.
void make_output_folder(const std::string& path);

}  // namespace vkm::host::io
