#pragma once
// Intermediate tensors for a recorded network: a tensor handed back after its
// last use (in recording order) is handed out again to a later layer, so the
// memory stays near the largest set of simultaneously live activations. The
// Sequence's automatic barriers order the reuse (write after read).
#include <memory>
#include <vector>

#include "compute/tensor.hpp"

namespace vkm {

class Context;

class TensorPool {
 public:
  explicit TensorPool(Context& context) : ctx_(context) {}

  // A tensor of at least `floats` floats, not in use by anyone else.
  const Tensor& acquire(std::size_t floats);
  void release(const Tensor& tensor);

  std::size_t tensor_count() const { return slots_.size(); }
  std::size_t total_bytes() const;

 private:
  struct Slot {
    std::unique_ptr<Tensor> tensor;
    bool in_use = false;
  };
  Context& ctx_;
  std::vector<Slot> slots_;
};

}  // namespace vkm
