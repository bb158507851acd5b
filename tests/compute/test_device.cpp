// Device discovery and ranking, the instance, and the pipeline cache.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "compute/device.hpp"
#include "compute/error.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm {
namespace {

DeviceInfo fake(DeviceKind kind, bool compute = true) {
  DeviceInfo d;
  d.kind = kind;
  if (compute) d.compute_queue_family = 0;
  return d;
}

TEST(DeviceChoice, PrefersDiscreteThenIntegratedThenVirtualThenCpu) {
  unsetenv("VKMOCAP_DEVICE");
  std::vector<DeviceInfo> devices = {fake(DeviceKind::cpu), fake(DeviceKind::virtual_gpu),
                                     fake(DeviceKind::discrete_gpu), fake(DeviceKind::integrated_gpu)};
  EXPECT_EQ(choose_device(devices, std::nullopt), 2u);
  devices[2] = fake(DeviceKind::discrete_gpu, false);  // no compute queue: unusable
  EXPECT_EQ(choose_device(devices, std::nullopt), 3u);
  devices.erase(devices.begin() + 2, devices.end());
  EXPECT_EQ(choose_device(devices, std::nullopt), 1u);
}

TEST(DeviceChoice, ExplicitIndexAndEnvironment) {
  std::vector<DeviceInfo> devices = {fake(DeviceKind::cpu), fake(DeviceKind::discrete_gpu)};
  EXPECT_EQ(choose_device(devices, 0), 0u);
  EXPECT_THROW(choose_device(devices, 5), Error);
  setenv("VKMOCAP_DEVICE", "0", 1);
  EXPECT_EQ(choose_device(devices, std::nullopt), 0u);
  setenv("VKMOCAP_DEVICE", "zero", 1);
  EXPECT_THROW(choose_device(devices, std::nullopt), Error);
  unsetenv("VKMOCAP_DEVICE");
}

// A scheduler's grant (Slurm's --gres=gpu sets CUDA_VISIBLE_DEVICES): the
// vendor's k-th GPU, or the GPU with that UUID; "no GPU" picks the CPU.
TEST(DeviceChoice, TheGpuASchedulerGranted) {
  unsetenv("VKMOCAP_DEVICE");
  unsetenv("ROCR_VISIBLE_DEVICES");
  auto gpu = [](uint32_t vendor, uint8_t tag) {
    DeviceInfo d = fake(DeviceKind::discrete_gpu);
    d.vendor_id = vendor;
    d.device_uuid.fill(0x11);
    d.device_uuid[15] = tag;
    return d;
  };
  DeviceInfo lavapipe = fake(DeviceKind::cpu);
  lavapipe.vendor_id = 0x10005;
  std::vector<DeviceInfo> devices = {gpu(0x1002, 1), gpu(0x10de, 2), lavapipe, gpu(0x10de, 3)};
  setenv("CUDA_VISIBLE_DEVICES", "1", 1);
  EXPECT_EQ(choose_device(devices, std::nullopt), 3u);  // NVIDIA's second GPU
  setenv("CUDA_VISIBLE_DEVICES", "0,1", 1);
  EXPECT_EQ(choose_device(devices, std::nullopt), 1u);  // a task uses the first it is given
  setenv("CUDA_VISIBLE_DEVICES", "GPU-11111111-1111-1111-1111-111111111103", 1);
  EXPECT_EQ(choose_device(devices, std::nullopt), 3u);
  setenv("CUDA_VISIBLE_DEVICES", "GPU-11111111-1111-1111-1111-1111111111AA", 1);
  std::string why;
  EXPECT_FALSE(granted_gpu(devices, &why).has_value());
  EXPECT_NE(why.find("no Vulkan device has that UUID"), std::string::npos) << why;
  EXPECT_EQ(choose_device(devices, std::nullopt), 0u);  // nothing matched: the best-ranked
  setenv("CUDA_VISIBLE_DEVICES", "", 1);
  EXPECT_EQ(choose_device(devices, std::nullopt), 2u);  // no GPU granted: the CPU
  setenv("CUDA_VISIBLE_DEVICES", "NoDevFiles", 1);
  EXPECT_EQ(choose_device(devices, std::nullopt), 2u);
  setenv("CUDA_VISIBLE_DEVICES", "7", 1);
  EXPECT_EQ(choose_device(devices, std::nullopt), 0u);
  EXPECT_EQ(choose_device(devices, 1), 1u);  // --device wins over the grant
  unsetenv("CUDA_VISIBLE_DEVICES");
  setenv("ROCR_VISIBLE_DEVICES", "0", 1);
  EXPECT_EQ(choose_device(devices, std::nullopt), 0u);
  unsetenv("ROCR_VISIBLE_DEVICES");
}

TEST(DeviceChoice, NoDeviceIsAClearError) {
  try {
    choose_device({}, std::nullopt);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no Vulkan device"), std::string::npos);
  }
  EXPECT_THROW(choose_device({fake(DeviceKind::cpu, false)}, std::nullopt), Error);
}

class DeviceTest : public test::VulkanTest {};

TEST_F(DeviceTest, ReportsLimits) {
  const DeviceInfo& info = ctx().device().info();
  EXPECT_FALSE(info.name.empty());
  EXPECT_GE(info.max_storage_buffer_range, 1u << 27 >> 1);
  EXPECT_GE(info.max_workgroup_invocations, 128u);
  EXPECT_GE(info.max_push_constants_size, 128u);
  EXPECT_TRUE(info.compute_queue_family.has_value());
}

TEST_F(DeviceTest, PipelineCacheIsWrittenToDisk) {
  auto dir = std::filesystem::temp_directory_path() / "vkmocap-cache-test";
  std::filesystem::remove_all(dir);
  setenv("VKMOCAP_CACHE_DIR", dir.c_str(), 1);
  const char* no_cache = std::getenv("VKMOCAP_NO_PIPELINE_CACHE");
  std::string saved = no_cache ? no_cache : "";
  unsetenv("VKMOCAP_NO_PIPELINE_CACHE");
  ctx().kernel("eltwise").pipeline(std::vector<uint32_t>{64});
  ctx().device().save_pipeline_cache();
  EXPECT_TRUE(std::filesystem::exists(ctx().device().pipeline_cache_file()));
  // At least the header that ties it to this device (lavapipe stores no pipelines in it).
  EXPECT_GE(std::filesystem::file_size(ctx().device().pipeline_cache_file()), 32u);
  // A second device reads it back (a corrupt file would simply be ignored).
  {
    Instance instance(InstanceOptions{});
    Device device(instance, ctx().device().info().index);
  }
  unsetenv("VKMOCAP_CACHE_DIR");
  if (!saved.empty()) setenv("VKMOCAP_NO_PIPELINE_CACHE", saved.c_str(), 1);
  std::filesystem::remove_all(dir);
}

TEST_F(DeviceTest, UnknownKernelIsAnError) { EXPECT_THROW(ctx().kernel("no_such_shader"), Error); }

}  // namespace
}  // namespace vkm
