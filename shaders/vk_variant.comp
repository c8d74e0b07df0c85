#version 450
// Test kernel of the Vulkan layer: y[i] = DUALMAP_VARIANT for i < n, so that
// tests/vk_layer_test.cpp sees which specialisation its pipeline was built with.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DUALMAP_WORKGROUP_SIZE) in;
layout(std430, binding = 0) buffer Y { float y[]; };
layout(push_constant) uniform Push { VkSaxpyPush push; };

void main() {
  const uint i = DUALMAP_ITEM_INDEX();
  if (i < push.n) y[i] = float(DUALMAP_VARIANT);
}
