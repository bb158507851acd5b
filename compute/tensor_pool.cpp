#include "compute/tensor_pool.hpp"

#include "compute/error.hpp"

namespace vkm {

const Tensor& TensorPool::acquire(std::size_t floats) {
  const std::size_t bytes = std::max<std::size_t>(floats, 1) * 4;
  // Best fit among the free tensors; else the largest free one grows (re-created) if none fits.
  Slot* best = nullptr;
  for (Slot& s : slots_)
    if (!s.in_use && s.tensor->bytes() >= bytes && (!best || s.tensor->bytes() < best->tensor->bytes())) best = &s;
  if (!best) {
    slots_.push_back({std::make_unique<Tensor>(ctx_, bytes), false});
    best = &slots_.back();
  }
  best->in_use = true;
  return *best->tensor;
}

void TensorPool::release(const Tensor& tensor) {
  for (Slot& s : slots_)
    if (s.tensor.get() == &tensor) {
      if (!s.in_use) throw Error("TensorPool: tensor released twice");
      s.in_use = false;
      return;
    }
  throw Error("TensorPool: tensor does not belong to this pool");
}

std::size_t TensorPool::total_bytes() const {
  std::size_t total = 0;
  for (const Slot& s : slots_) total += s.tensor->bytes();
  return total;
}

}  // namespace vkm
