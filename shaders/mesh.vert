#version 450
// Posed meshes in image coordinates: x, y in pixels (y down, as Vulkan's
// clip space), z a relative depth (the camera looks along +z: smaller is nearer).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 0) out float shade;
layout(push_constant) uniform Params { float width, height, z_near, z_far; } p;

void main() {
  const float depth = (position.z - p.z_near) / max(p.z_far - p.z_near, 1e-6);
  gl_Position = vec4(2.0 * position.x / p.width - 1.0, 2.0 * position.y / p.height - 1.0, clamp(depth, 0.0, 1.0), 1.0);
  // Lit from the camera: |n.z| / |n| (host/render/mesh_shading.hpp's shade_of).
  // On CPU devices the host rasterizer draws instead: lavapipe's 16-wide
  // graphics code crashes LLVM 15 on some AVX-512 CPUs (cpu_rasterizer.hpp).
  shade = 0.35 + 0.65 * abs(normal.z) / max(sqrt(dot(normal, normal)), 1e-12);
}
