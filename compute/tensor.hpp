#pragma once
// A tensor is a storage buffer of plain values on the device (a VkBuffer on
// a sub-allocated range). On unified-memory devices (lavapipe, integrated
// GPUs) it is mapped and read/written in place; elsewhere through staging.
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "compute/memory_pool.hpp"

namespace vkm {

class Context;

class Tensor {
 public:
  Tensor(Context& context, std::size_t bytes);
  template <class T>
  static Tensor of(Context& context, std::size_t count) { return Tensor(context, count * sizeof(T)); }
  template <class T>
  static Tensor from(Context& context, std::span<const T> values) {
    Tensor t(context, values.size_bytes());
    t.write(values.data(), values.size_bytes());
    return t;
  }
  ~Tensor();
  Tensor(Tensor&& other) noexcept;
  Tensor& operator=(Tensor&& other) noexcept;
  Tensor(const Tensor&) = delete;
  Tensor& operator=(const Tensor&) = delete;

  VkBuffer buffer() const { return buffer_; }
  std::size_t bytes() const { return bytes_; }
  bool host_mapped() const { return allocation_.mapped != nullptr; }

  void write(const void* data, std::size_t bytes, std::size_t offset = 0);
  void read(void* data, std::size_t bytes, std::size_t offset = 0) const;

  template <class T>
  void upload(std::span<const T> values, std::size_t first = 0) {
    write(values.data(), values.size_bytes(), first * sizeof(T));
  }
  template <class T>
  std::vector<T> download() const {
    std::vector<T> values(bytes_ / sizeof(T));
    read(values.data(), values.size() * sizeof(T));
    return values;
  }

 private:
  void release();
  void check_range(std::size_t bytes, std::size_t offset) const;

  Context* context_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  std::size_t bytes_ = 0;
  Allocation allocation_;
};

}  // namespace vkm
