#pragma once
// Case files as in ../shared/golden/smplx/: inputs under the smplx package's
// forward() argument names, options as a JSON byte string (`options`).
#include <string>

#include "models/formats/npz.hpp"
#include "smplx/forward.hpp"

namespace vkm::smplx {

struct CaseFile {
  ForwardOptions options;
  Params<double> params;
  int num_betas = 10, num_expression = 10;
};

// Reads a case file; missing inputs are zeros. Throws formats::FormatError.
CaseFile read_case_file(const std::string& path);
CaseFile case_from_npz(const formats::NpzFile& file, const std::string& path);

}  // namespace vkm::smplx
