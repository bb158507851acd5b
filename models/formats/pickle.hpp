#pragma once
// A pickle reader for what torch.save and numpy emit, and nothing more. It
// never executes anything: GLOBAL opcodes name a callable, REDUCE/NEWOBJ/BUILD
// only record "call X with these arguments" as a node, and a global outside
// the allow-list is refused with an error naming it. The callers interpret
// the few allowed calls (OrderedDict, tensor and ndarray rebuilds).
#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace vkm::formats {

struct PickleValue;
using PickleRef = std::shared_ptr<PickleValue>;

struct PickleValue {
  enum class Kind { none, boolean, integer, floating, string, bytes, tuple, list, dict, global, call, persistent };
  Kind kind = Kind::none;
  bool boolean = false;
  int64_t integer = 0;
  double floating = 0;
  std::string text;                                  // string, bytes; global: "module.name"
  std::vector<PickleRef> items;                      // tuple, list; call: [callable, args, state...]
  std::vector<std::pair<PickleRef, PickleRef>> entries;  // dict (insertion order)
  PickleRef build_state;                             // call: the argument of BUILD, if any

  bool is(Kind k) const { return kind == k; }
  const PickleRef& callable() const { return items.at(0); }
  const PickleRef& args() const { return items.at(1); }
};

// The globals torch.save (state dicts, tensors) and numpy arrays need.
const std::set<std::string>& default_allowed_globals();

// Parses one pickle starting at `offset` of `bytes`; advances offset past STOP.
// `where` names the file in errors; `persistent_load` turns a persistent id
// into a value (storages); globals outside `allowed` are refused.
PickleRef parse_pickle(const std::string& bytes, std::size_t& offset, const std::string& where,
                       const std::set<std::string>& allowed = default_allowed_globals());

}  // namespace vkm::formats
